"""The docs speak about the product: no work-log wording, every relative link resolves, and the
README's C++ snippet compiles."""

import glob
import os
import re
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), os.pardir))
DOCS = sorted(
    [os.path.join(ROOT, "README.md"), os.path.join(ROOT, "bench", "RESULTS.md")]
    + glob.glob(os.path.join(ROOT, "docs", "*.md"))
)
PACKAGE = sorted(glob.glob(os.path.join(ROOT, "python", "gpiftc", "**", "*.py"), recursive=True))  # subpackages too

WORK_LOG = [
    r"\bissues?\s*#?\d+",
    r"\(issue",
    r"\bsessions?\b",
    r"\bthis run\b",
    r"\bour machine\b",
    r"\bof ours\b",
    r"\bfound while\b",
    r"\bthis (machine|vm)\b",
    r"\bthe same hour\b",
    r"\bthe report\b",
]


def _read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def _rel(path):
    return os.path.relpath(path, ROOT)


@pytest.mark.parametrize("path", DOCS + PACKAGE, ids=_rel)
def test_no_work_log_wording(path):
    text = _read(path)
    found = [
        (m.group(0), text.count("\n", 0, m.start()) + 1)
        for pattern in WORK_LOG
        for m in re.finditer(pattern, text, re.I)
    ]
    assert not found, f"{_rel(path)}: work-log wording (phrase, line): {found}"


def _without_code(text):
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    return re.sub(r"`[^`\n]*`", "", text)


def _slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(path):
    text = _read(path)
    ids = set(re.findall(r'<a id="([^"]+)"', text))
    ids |= {_slug(h) for h in re.findall(r"^#+ (.*)$", _without_code(text), re.M)}
    return ids


def links(path):
    """(target file or None for this one, anchor or None) of every relative markdown link."""
    for target in re.findall(r"\]\(([^)\s]+)\)", _without_code(_read(path))):
        if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        yield file or None, anchor or None


@pytest.mark.parametrize("path", DOCS, ids=_rel)
def test_relative_links_resolve(path):
    broken = []
    for file, anchor in links(path):
        dest = os.path.normpath(os.path.join(os.path.dirname(path), file)) if file else path
        if not os.path.exists(dest):
            broken.append(f"{file} (no such file)")
        elif not dest.startswith(ROOT + os.sep):
            broken.append(f"{file} (outside the repository)")
        elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
            broken.append(f"{file or ''}#{anchor} (no such anchor)")
    assert not broken, f"{_rel(path)}: broken links: {broken}"


def test_link_checker_finds_a_broken_link(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("## A heading\n[ok](#a-heading) [bad](#nowhere) [gone](missing.md) `[code](x.md)`\n")
    assert set(links(str(page))) == {(None, "a-heading"), (None, "nowhere"), ("missing.md", None)}
    assert "a-heading" in anchors(str(page)) and "nowhere" not in anchors(str(page))


def _eigen_include():
    for entry in sys.path + ["/usr"]:
        for sub in ("cmeel.prefix/include/eigen3", "include/eigen3"):
            if os.path.isfile(os.path.join(entry, sub, "Eigen", "Core")):
                return os.path.join(entry, sub)
    return None


def test_readme_cpp_snippet_compiles(tmp_path):
    """The README's step-by-step C++ snippet, wrapped in a function that declares its inputs."""
    cxx, eigen = shutil.which(os.environ.get("CXX", "g++")), _eigen_include()
    if not cxx or not eigen:
        pytest.skip("needs a C++ compiler and Eigen 3.4 (cmeel-eigen or libeigen3-dev)")
    readme = _read(os.path.join(ROOT, "README.md"))
    section = readme[readme.index("## C++ use") :]
    snippet = re.search(r"```cpp\n(.*?)```", section, re.S).group(1)
    includes = [line for line in snippet.splitlines() if line.startswith("#include")]
    body = "\n".join(line for line in snippet.splitlines() if not line.startswith("#include"))
    source = (
        "\n".join(includes)
        + """
int main() {
  const gpiftc::Vec<double, 1> q0 = gpiftc::Vec<double, 1>::Zero(), dq0 = q0, q = q0, dq = q0, q_d = q0,
                               dq_d = q0, ddq_d = q0;
"""
        + body
        + """
  return out.status == gpiftc::step_ok ? 0 : 1;
}
"""
    )
    src = tmp_path / "snippet.cpp"
    src.write_text(source)
    exe = tmp_path / "snippet"
    p = subprocess.run(
        [
            cxx,
            "-std=c++17",
            "-O0",
            "-I",
            os.path.join(ROOT, "cpp", "include"),
            "-isystem",
            eigen,
            str(src),
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert subprocess.run([str(exe)]).returncode == 0  # one tick on the reference: status step_ok
