# pre-commit install, then every commit runs the checks .ci/run runs (pinned as in pyproject's
# `lint` extra): ruff lint and format and mypy for Python, clang-format (.clang-format) for C and C++.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        types: [python]
      - id: mypy
        name: mypy
        entry: mypy  # the package as a whole ([tool.mypy] files), with the types numpy and matplotlib ship
        language: python
        additional_dependencies: ["mypy==2.4.1", "numpy>=1.23", "matplotlib>=3.6"]
        types_or: [python, pyi]
        files: ^(python/gpiftc/|tests/typing_snippet\.py$)
        pass_filenames: false
      - id: clang-format
        name: clang-format
        entry: clang-format -i
        language: python
        additional_dependencies: ["clang-format==23.1.5"]
        types_or: [c, c++]
        exclude: ^examples/firmware_mcu/gains\.h$  # generated (.clang-format-ignore)
