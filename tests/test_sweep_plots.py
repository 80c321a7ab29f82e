"""The sweep figures (gpiftc.plots): a figure of their own is written and closed; one drawn on
given axes is the caller's, left open."""

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from gpiftc.plots import plot_tolerance_map, plot_tolerated_histogram  # noqa: E402

ROWS = np.array(
    [(x, y, 0.5 * x * y, 2.0, x * y < 4.0) for x in (1.0, 2.0, 3.0) for y in (0.5, 1.0, 2.0)],
    dtype=[
        ("actuator_fault.onset", "f8"),
        ("actuator_fault.magnitude", "f8"),
        ("max_error_deg", "f8"),
        ("error_limit_deg", "f8"),
        ("tolerant", "?"),
    ],
)
LIMITS = np.array([(0, 1.5), (1, 2.5), (2, np.nan)], dtype=[("sample", "i8"), ("tolerated", "f8")])


@pytest.mark.parametrize("plot, rows", [(plot_tolerance_map, ROWS), (plot_tolerated_histogram, LIMITS)])
def test_an_own_figure_is_saved_and_closed_given_axes_stay_open(tmp_path, plot, rows):
    plt.close("all")
    path = tmp_path / "figure.png"
    fig = plot(rows, path=str(path))
    assert path.stat().st_size > 0 and not plt.fignum_exists(fig.number)
    mine, ax = plt.subplots()
    assert plot(rows, ax=ax, path=str(tmp_path / "on-axes.png")) is mine
    assert plt.fignum_exists(mine.number) and (tmp_path / "on-axes.png").exists()
    assert plot(rows) is not mine and len(plt.get_fignums()) == 2  # no path: the new figure is returned open
    plt.close("all")
