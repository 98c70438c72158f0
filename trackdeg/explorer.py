"""The book's speed explorer: E_b/c_b against speed over a small design grid, as data and as a page.

:func:`explorer_grid` computes the dissipation per unit ballast damping (eqs 42-43) over a
grid of speeds and four design parameters, with the first wheel/track resonance of every
design; :func:`explorer_html` turns it into a self-contained HTML fragment (native range
sliders, inline SVG drawn by plain JavaScript, the data embedded as JSON) that needs no
server and no network.
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import xarray as xr

from . import (
    DEFAULT_NUMERICS,
    NOMINAL_TRACK,
    NOMINAL_WHEEL,
    Numerics,
    Track,
    Wheel,
    first_resonance,
    sweep,
    with_parameters,
)

EXPLORER_LEVELS = {
    "ballast_stiffness": (30e6, 50e6, 100e6, 200e6),
    "pad_stiffness": (30e6, 1000e6),
    "sleeper_spacing": (0.5, 0.6, 0.7),
    "ballast_damping": (27.5e3, 55e3, 110e3),
}
"""Default levels of the explorer's design sliders, SI units: Table 1's range of the ballast
stiffness with two steps between, the soft and the nominal pad, Table 1's sleeper spacings, and
the nominal ballast damping halved and doubled."""

_SLIDERS = {  # name: (label as HTML, unit shown, factor from SI)
    "ballast_stiffness": ("ballast stiffness <i>k</i><sub>b</sub>", "MN/m", 1e-6),
    "pad_stiffness": ("pad stiffness <i>k</i><sub>p</sub>", "MN/m", 1e-6),
    "sleeper_spacing": ("sleeper spacing <i>l</i><sub>s</sub>", "m", 1.0),
    "ballast_damping": ("ballast damping <i>c</i><sub>b</sub>", "kN s/m", 1e-3),
}


def explorer_grid(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, speeds_kmh=None,
                  levels: dict | None = None, *, beam: str = "timoshenko",
                  numerics: Numerics = DEFAULT_NUMERICS, sleepers: int = 30,
                  n_workers: int | None = None) -> xr.Dataset:
    """E_b/c_b over speeds and a grid of designs, and each design's first wheel/track resonance.

    Parameters
    ----------
    track, wheel : Track, Wheel
        The base design; the parameters of ``levels`` are replaced, the others kept.
    speeds_kmh : sequence of float, optional
        Train speeds [km/h]; default 20 to 300 km/h in steps of 10 km/h.
    levels : dict, optional
        Track/Wheel parameter name -> values [SI]; default :data:`EXPLORER_LEVELS`.
    beam, numerics
        As in :func:`trackdeg.solve`.
    sleepers : int
        Sleepers modelled on each side in the receptance of :func:`trackdeg.first_resonance`.
    n_workers : int, optional
        Worker processes of :func:`trackdeg.sweep`.

    Returns
    -------
    xarray.Dataset
        ``energy_per_unit_damping`` [m2 s-1] over the ``levels`` dimensions and ``speed_kmh``,
        ``error_estimate``, and ``first_resonance`` [Hz] over the ``levels`` dimensions.

    References
    ----------
    Sadri & Steenbergen (2018), Section 3.2 (peaks where v / l_s meets the first resonance).
    """
    levels = dict(EXPLORER_LEVELS if levels is None else levels)
    speeds_kmh = np.arange(20.0, 301.0, 10.0) if speeds_kmh is None else np.asarray(speeds_kmh, float)
    ds = sweep(track, wheel, speed_kmh=list(speeds_kmh), beam=beam, numerics=numerics, n_workers=n_workers,
               progress=False, **{k: list(v) for k, v in levels.items()})
    f1 = np.empty([len(v) for v in levels.values()])
    for index in itertools.product(*(range(len(v)) for v in levels.values())):
        values = {k: v[i] for (k, v), i in zip(levels.items(), index)}
        t, w = with_parameters(track, wheel, **values)
        f1[index] = first_resonance(t, wheel=w, beam=beam, sleepers=sleepers)
    ds["first_resonance"] = (tuple(levels), f1, {"units": "Hz", "long_name": "first wheel/track resonance, "
                                                 "wheel above a sleeper"})
    return ds


def _slider(name: str) -> tuple[str, str, float]:
    """Label (HTML), unit and factor from SI of a slider; an unknown parameter shows its name in SI units."""
    return _SLIDERS.get(name, (name.replace("_", " "), "SI", 1.0))


def explorer_html(grid: xr.Dataset, reference: dict | None = None, element_id: str = "td-explorer") -> str:
    """A self-contained HTML fragment that draws ``grid`` (from :func:`explorer_grid`) with sliders.

    Parameters
    ----------
    grid : xarray.Dataset
        Output of :func:`explorer_grid`; its design dimensions become sliders.
    reference : dict, optional
        Design dimension -> value [SI] of a reference curve drawn in grey (default: each
        dimension's middle level).
    element_id : str
        HTML id of the fragment (several explorers on one page need different ids).

    Returns
    -------
    str
        HTML: one ``<input type="range">`` per design parameter and two for the speed range
        [km/h], an inline ``<svg>`` and a script with the data as JSON.
    """
    energy = grid["energy_per_unit_damping"].transpose(..., "speed_kmh")
    dims = [d for d in energy.dims if d != "speed_kmh"]
    ref = {d: int(np.argmin(np.abs(grid[d].values - reference[d]))) if reference else grid.sizes[d] // 2
           for d in dims}
    data = {
        "speeds": [float(v) for v in grid["speed_kmh"].values],
        "energy": np.round(energy.values.reshape(-1, grid.sizes["speed_kmh"]) * 1e4, 5).tolist(),
        "f1": np.round(grid["first_resonance"].transpose(*dims).values.ravel(), 3).tolist(),
        "sliders": [{"name": d, "label": _slider(d)[0], "unit": _slider(d)[1],
                     "values": [float(v) * _slider(d)[2] for v in grid[d].values],
                     "si": [float(v) for v in grid[d].values], "ref": ref[d]} for d in dims],
    }
    return (_TEMPLATE.replace("__ID__", element_id)
            .replace("__DATA__", json.dumps(data, separators=(",", ":"))))


_TEMPLATE = """<div id="__ID__" class="td-explorer" style="font-size:0.9em;max-width:720px">
<form class="td-controls"
 style="display:grid;grid-template-columns:13em 1fr 7em;gap:0.2em 0.6em;align-items:center"></form>
<svg class="td-plot" viewBox="0 0 720 400" width="100%" role="img"
 aria-label="dissipation per unit ballast damping against speed"
 style="background:#fff;border:1px solid #ddd"></svg>
<p class="td-caption" style="margin:0.3em 0"></p>
</div>
<script>
(function () {
  const D = __DATA__, root = document.getElementById("__ID__");
  const form = root.querySelector("form"), svg = root.querySelector("svg"), cap = root.querySelector(".td-caption");
  const W = 720, H = 400, L = 64, R = 16, T = 16, B = 48, NS = "http://www.w3.org/2000/svg";
  const inputs = {};
  const SUB = t => '<tspan baseline-shift="sub" font-size="9">' + t + '</tspan>';
  function slider(name, label, max, value, text) {
    const id = "__ID__-" + name, lab = document.createElement("label"), out = document.createElement("output");
    lab.htmlFor = id; lab.innerHTML = label;
    const inp = document.createElement("input");
    Object.assign(inp, {type: "range", id: id, name: name, min: 0, max: max, step: 1, value: value});
    inp.addEventListener("input", () => { out.textContent = text(+inp.value); draw(); });
    out.textContent = text(value); form.append(lab, inp, out); inputs[name] = inp;
  }
  const fmt = v => (Math.abs(v) >= 100 ? v.toFixed(0) : +v.toPrecision(3)).toString();
  D.sliders.forEach(s => slider(s.name, s.label, s.values.length - 1, s.ref, i => fmt(s.values[i]) + " " + s.unit));
  const n = D.speeds.length;
  slider("speed_min", "lowest speed", n - 2, 0, i => fmt(D.speeds[i]) + " km/h");
  slider("speed_max", "highest speed", n - 1, n - 1, i => fmt(D.speeds[i]) + " km/h");
  function flat(pick) {
    let k = 0;
    D.sliders.forEach(s => { k = k * s.values.length + pick(s); });
    return k;
  }
  function el(tag, attrs, text) {
    const e = document.createElementNS(NS, tag);
    for (const a in attrs) e.setAttribute(a, attrs[a]);
    if (text !== undefined) e.textContent = text;
    svg.appendChild(e); return e;
  }
  function ticks(lo, hi, count) {
    const raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map(m => m * mag).find(s => s >= raw);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push(+v.toPrecision(12));
    return out;
  }
  function draw() {
    let i0 = +inputs.speed_min.value, i1 = +inputs.speed_max.value;
    if (i1 <= i0) { i1 = i0 + 1; inputs.speed_max.value = i1; }
    const k = flat(s => +inputs[s.name].value), kref = flat(s => s.ref);
    const x0 = D.speeds[i0], x1 = D.speeds[i1], cur = D.energy[k], ref = D.energy[kref];
    const ymax = Math.max(...cur.slice(i0, i1 + 1), ...ref.slice(i0, i1 + 1)) * 1.08;
    const X = v => L + (v - x0) / (x1 - x0) * (W - L - R), Y = e => H - B - e / ymax * (H - T - B);
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    ticks(x0, x1, 6).forEach(v => { el("line", {x1: X(v), x2: X(v), y1: T, y2: H - B, stroke: "#eee"});
      el("text", {x: X(v), y: H - B + 16, "text-anchor": "middle", "font-size": 12}, fmt(v)); });
    ticks(0, ymax, 5).forEach(v => { el("line", {x1: L, x2: W - R, y1: Y(v), y2: Y(v), stroke: "#eee"});
      el("text", {x: L - 6, y: Y(v) + 4, "text-anchor": "end", "font-size": 12}, fmt(v)); });
    el("text", {x: (L + W - R) / 2, y: H - 10, "text-anchor": "middle", "font-size": 13}, "speed (km/h)");
    el("text", {x: 14, y: (T + H - B) / 2, "text-anchor": "middle", "font-size": 13,
                transform: "rotate(-90 14 " + (T + H - B) / 2 + ")"}).innerHTML =
      "<tspan font-style=\\"italic\\">E</tspan>" + SUB("b") + "/<tspan font-style=\\"italic\\">c</tspan>" + SUB("b")
      + " (10\\u207b\\u2074 m\\u00b2/s)";
    const ls = D.sliders.find(s => s.name === "sleeper_spacing");
    const spacing = ls ? ls.si[+inputs.sleeper_spacing.value] : NaN, f1 = D.f1[k], lines = [];
    [1, 2, 3].forEach(m => { const v = 3.6 * f1 * spacing / m;
      if (v >= x0 && v <= x1) { lines.push(m); el("line", {class: "td-resonance", x1: X(v), x2: X(v), y1: T, y2: H - B,
        stroke: "#c0392b", "stroke-dasharray": "5 4"});
        el("text", {x: X(v) + 3, y: T + 12 + 14 * (m - 1), "font-size": 12, fill: "#c0392b"}).innerHTML =
           "<tspan font-style=\\"italic\\">f</tspan>\\u2081<tspan font-style=\\"italic\\"> l</tspan>" + SUB("s")
           + (m === 1 ? "" : "/" + m); } });
    const path = e => e.slice(i0, i1 + 1).map((y, j) => (j ? "L" : "M") + X(D.speeds[i0 + j]).toFixed(1) + " "
                                                 + Y(y).toFixed(1)).join(" ");
    el("path", {class: "td-reference", d: path(ref), fill: "none", stroke: "#999", "stroke-width": 1.5});
    el("path", {class: "td-curve", d: path(cur), fill: "none", stroke: "#1f4e9c", "stroke-width": 2.5});
    cap.innerHTML = "Blue: the design set by the sliders; grey: the reference design. Dashed: speeds at which "
      + "the sleeper-passing frequency <i>v</i>/<i>l</i><sub>s</sub> (or a multiple of it) meets the first "
      + "wheel/track resonance <i>f</i><sub>1</sub> = " + f1.toFixed(1) + " Hz of the blue design.";
  }
  draw();
})();
</script>
"""
