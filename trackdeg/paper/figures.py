"""One figure style for the whole book, the figure helpers the chapters share, and the model schematic (Fig 1).

Figures are drawn at the width of the book's text column (:data:`COLUMN_WIDTH`)
so that their text shows at the size of the body text; legends sit outside the
data.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patches

from ..parameters import PARAMETERS

LEVEL_STYLE = {"lower": dict(color="#1f77b4", ls="--"), "nominal": dict(color="k", ls="-"),
               "upper": dict(color="#d62728", ls="-.")}
COLUMN_WIDTH = 7.0
"""Width of the book's text column at 1280 px, inches at the figure dpi."""
STYLE = {"figure.figsize": (COLUMN_WIDTH, 3.9), "figure.dpi": 100, "savefig.dpi": 100, "axes.grid": True,
         "grid.alpha": 0.3, "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": False,
         "font.size": 12, "axes.titlesize": "medium", "legend.fontsize": "medium",
         "figure.constrained_layout.use": True}
ENERGY_LABEL = r"$E_\mathrm{b}/c_\mathrm{b}$ per passage ($10^{-4}$ m$^2$/s)"
SPEED_LABEL = "train speed (km/h)"


def use_style() -> None:
    """Apply the book's matplotlib style."""
    plt.rcParams.update(STYLE)


def plot_levels(ax, ds, parameter, variable="energy_per_unit_damping", scale=1e4, extra=None):
    """Plot ``variable`` against speed for the lower/nominal/upper levels of ``parameter``.

    A level whose value equals the nominal one (the pad stiffness's upper level,
    the rail profile's lower one in Table 1) is not drawn twice. ``extra`` maps
    further parameter values (SI) to curves along ``speed`` (e.g. an
    intermediate level that Table 1 also lists). Values are labelled in the
    display unit of :data:`trackdeg.paper.tables.SYMBOLS`.
    """
    from ..sweeps import level_values
    from .symbols import SYMBOLS, display

    sub = ds.sel(parameter=parameter)
    key = "bending_stiffness" if parameter == "rail_profile" else parameter
    unit = SYMBOLS[key][2]
    values = level_values(ds, parameter)
    nominal = float(values.sel(level="nominal"))
    curves = []
    for level in sub.level.values:
        value = float(values.sel(level=level))
        if level != "nominal" and value == nominal:
            continue
        curves.append((value, str(level), sub[variable].sel(level=level), LEVEL_STYLE[str(level)]))
    for value, curve in (extra or {}).items():
        curves.append((float(value), "also in Table 1", curve, dict(color="#9467bd", ls=":")))
    for value, level, curve, style in sorted(curves, key=lambda c: c[0]):
        ax.plot(curve.speed_kmh, curve * scale, label=f"{display(key, value):.4g} {unit} ({level})", **style)
    ax.set_xlabel(SPEED_LABEL)
    plot_legend(ax, SYMBOLS[key][0])
    return ax


def levels_figure(ds, parameter, title, variable="energy_per_unit_damping", scale=1e4, ylabel=ENERGY_LABEL,
                  extra=None, marks_kmh=(), marks_label="", dominant=None):
    """One figure of ``variable`` against speed at the Table 1 levels of ``parameter`` (Figs 5, 7-14).

    ``marks_kmh`` draws dashed vertical lines, named ``marks_label`` in the legend
    (e.g. the operational window of conventional lines). When the largest curve
    peaks more than ``dominant`` times higher than every other, the figure gets a
    second panel: the upper panel is scaled to the other curves (the dominant one
    runs off its top), the lower one shows the dominant curve in full (``None``:
    never).
    """
    sub = ds[variable].sel(parameter=parameter)
    peaks = sorted(float(sub.sel(level=lvl).max()) for lvl in sub.level.values)
    split = dominant is not None and len(peaks) > 1 and peaks[-2] > 0 and peaks[-1] > dominant * peaks[-2]
    height = 6.6 if split else (4.4 if marks_label else 3.4)
    fig, axs = plt.subplots(2 if split else 1, 1, figsize=(COLUMN_WIDTH, height), sharex=True, squeeze=False,
                            height_ratios=(1.4, 1) if split else None)
    plot_levels(axs[0, 0], ds, parameter, variable, scale, extra)
    axs[0, 0].set(title=title, ylabel=ylabel, xlim=(0, 300), ylim=(0, None))
    if split:
        top = str(sub.level.values[int(np.argmax([float(sub.sel(level=lv).max()) for lv in sub.level.values]))])
        curve = sub.sel(level=top)
        axs[0, 0].set_ylim(0, 1.25 * peaks[-2] * scale)
        axs[0, 0].set_xlabel("")
        axs[1, 0].plot(curve.speed_kmh, curve * scale, **LEVEL_STYLE[top])
        axs[1, 0].set(xlabel=SPEED_LABEL, ylabel=ylabel, ylim=(0, None),
                      title=f"{top} level in full (runs off the upper panel)")
    for ax in axs[:, 0]:
        for i, kmh in enumerate(marks_kmh):
            ax.axvline(kmh, color="0.4", ls="--", lw=1, label=marks_label if i == 0 and ax is axs[0, 0] else None)
    if split or marks_label:  # the legend under the figure, so that the panels keep the column's width
        legend = axs[0, 0].get_legend()
        handles, labels = axs[0, 0].get_legend_handles_labels()
        title = legend.get_title().get_text()
        legend.remove()
        fig.legend(handles, labels, loc="outside lower center", ncols=2, title=title)
    return fig


def plot_legend(ax, title=None):
    """The legend of ``ax`` outside the axes on the right, off the data."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), title=title)


def history_figure(hist, sleeper_spacing, wheel_load, title):
    """Time histories of one solution (a :func:`trackdeg.paper.studies.history_dataset`).

    Upper row over one sleeper period: contact force against the static load;
    rail deflection under the wheel and wheel displacement. Lower row: the
    displacement and velocity of sleeper 0 as the wheel passes it. Displacements
    in mm (down positive), forces in kN.
    """
    fig, axs = plt.subplots(2, 2, figsize=(COLUMN_WIDTH, 7.0))
    xs = hist.position / sleeper_spacing
    x0 = hist.sleeper_time * hist.attrs["speed"] / sleeper_spacing
    axs[0, 0].plot(xs, hist.contact_force / 1e3, "k", label="contact force $F_c$")
    axs[0, 0].axhline(wheel_load / 1e3, color="0.5", ls=":", label="static load $Q$")
    axs[0, 0].set_ylabel("force (kN)")
    axs[0, 1].plot(xs, 1e3 * hist.rail_deflection, "k", label="rail under the wheel")
    axs[0, 1].plot(xs, 1e3 * hist.wheel_displacement, "C3--", label="wheel")
    axs[0, 1].set_ylabel("displacement, down (mm)")
    axs[1, 0].plot(x0, 1e3 * hist.sleeper_displacement, "k")
    axs[1, 0].set_ylabel("sleeper 0 displ. (mm)")
    axs[1, 1].plot(x0, 1e3 * hist.sleeper_velocity, "k")
    axs[1, 1].set_ylabel("sleeper 0 velocity (mm/s)")
    for ax in axs[0]:
        ax.set_xlabel("wheel at $vt/l_s$")
        legend_below(ax, ncols=1)
    for ax in axs[1]:
        ax.set_xlabel("wheel at $vt/l_s$ from sleeper 0")
    fig.suptitle(title)
    return fig


def legend_below(ax, ncols=2):
    """Place the legend of ``ax`` under the axes, off the data."""
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=ncols, frameon=False)


def draw_schematic(ax=None, sleepers=5):
    """Draw the model of Fig 1: rail on pads, sleepers, ballast; the moving wheel."""
    sym = {name: info.symbol for name, info in PARAMETERS.items()}
    ax = ax or plt.gca()
    ax.set_aspect("equal")
    ax.axis("off")
    x = np.arange(sleepers) * 1.0
    ax.add_patch(patches.Rectangle((-0.6, 1.9), sleepers + 0.2, 0.12, color="0.3"))
    ax.text(sleepers - 0.35, 2.1, "rail: EI, ρA, κGA", ha="right", va="bottom")
    for xi in x:
        _spring_damper(ax, xi, 1.4, 1.9)
        ax.add_patch(patches.Rectangle((xi - 0.25, 1.1), 0.5, 0.3, color="#8c6d46"))
        _spring_damper(ax, xi, 0.45, 1.1)
        ax.plot([xi - 0.3, xi + 0.3], [0.45, 0.45], color="k", lw=1)
        ax.fill_between([xi - 0.3, xi + 0.3], 0.35, 0.45, color="0.8", hatch="///")
    ax.text(x[-1] + 0.35, 1.65, f"pad ${sym['pad_stiffness']}, {sym['pad_damping']}$", va="center")
    ax.text(x[-1] + 0.35, 1.25, f"sleeper ${sym['sleeper_mass']}$", va="center")
    ax.text(x[-1] + 0.35, 0.75, f"ballast ${sym['ballast_stiffness']}, {sym['ballast_damping']}$", va="center")
    xw = 1.5
    ax.add_patch(patches.Circle((xw, 2.95), 0.35, color="#555"))
    ax.text(xw + 0.45, 3.05, f"wheel ${sym['wheel_mass']}$, load ${sym['wheel_load']}$", va="center")
    _spring(ax, xw, 2.02, 2.6)
    ax.text(xw + 0.12, 2.3, f"${sym['contact_stiffness']}$", va="center")
    ax.annotate("", xy=(xw + 1.2, 3.5), xytext=(xw, 3.5), arrowprops=dict(arrowstyle="->"))
    ax.text(xw + 0.6, 3.58, "$v$", ha="center")
    ax.annotate("", xy=(x[1], 0.15), xytext=(x[2], 0.15), arrowprops=dict(arrowstyle="<->"))
    ax.text((x[1] + x[2]) / 2, 0.0, f"${sym['sleeper_spacing']}$", ha="center", va="top")
    ax.set_xlim(-0.8, sleepers + 1.6)
    ax.set_ylim(-0.2, 3.8)
    return ax


def _spring(ax, x, y0, y1, width=0.08, turns=5):
    y = np.linspace(y0, y1, 4 * turns + 1)
    xs = x + width * np.array([0, *np.tile([1, 0, -1, 0], turns)])[: y.size]
    ax.plot(xs, y, color="k", lw=1)


def _spring_damper(ax, x, y0, y1):
    _spring(ax, x - 0.1, y0, y1)
    ym = (y0 + y1) / 2
    ax.plot([x + 0.1, x + 0.1], [y0, ym - 0.06], color="k", lw=1)
    ax.plot([x + 0.1, x + 0.1], [ym + 0.02, y1], color="k", lw=1)
    ax.add_patch(patches.Rectangle((x + 0.04, ym - 0.08), 0.12, 0.14, fill=False, lw=1))
