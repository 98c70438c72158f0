"""The book's figure helpers on synthetic one-at-a-time data: panels, scaling and legends."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from trackdeg.paper import figures  # noqa: E402


def _levels(peaks):
    speed = np.arange(10.0, 301.0, 10.0) / 3.6
    bump = np.exp(-((speed * 3.6 - 150.0) / 20.0) ** 2)
    data = np.array([[1.0 + p * bump for p in peaks]])
    return xr.Dataset(
        {"y": (("parameter", "level", "speed"), data),
         "value_ballast_stiffness": (("level",), [30e6, 50e6, 200e6])},
        coords={"parameter": ["ballast_stiffness"], "level": ["lower", "nominal", "upper"], "speed": speed,
                "speed_kmh": ("speed", 3.6 * speed)})


@pytest.mark.parametrize("peaks,panels", [((1.0, 2.0, 3.0), 1), ((1.0, 2.0, 100.0), 2)])
def test_a_dominant_level_gets_its_own_panel_and_the_others_keep_their_scale(peaks, panels):
    fig = figures.levels_figure(_levels(peaks), "ballast_stiffness", "t", variable="y", scale=1.0,
                                marks_kmh=(80.0, 140.0), marks_label="window", dominant=4.0)
    axes = fig.axes
    assert len(axes) == panels
    others = max(1.0 + p for p in sorted(peaks)[:-1])
    assert axes[0].get_ylim()[1] < (1.0 + max(peaks)) if panels == 2 else axes[0].get_ylim()[1] >= 1.0 + max(peaks)
    if panels == 2:
        assert axes[0].get_ylim()[1] == pytest.approx(1.25 * others)
        assert axes[1].get_ylim()[1] >= 1.0 + max(peaks)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "window" in labels and len(labels) == 4
    plt.close(fig)


def test_without_marks_label_the_legend_stays_beside_the_axes():
    fig = figures.levels_figure(_levels((1.0, 2.0, 3.0)), "ballast_stiffness", "t", variable="y", scale=1.0)
    assert fig.legends == [] and fig.axes[0].get_legend() is not None
    plt.close(fig)


def test_no_second_panel_unless_asked():
    fig = figures.levels_figure(_levels((1.0, 2.0, 100.0)), "ballast_stiffness", "t", variable="y", scale=1.0)
    assert len(fig.axes) == 1
    plt.close(fig)
