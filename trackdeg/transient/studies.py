"""Studies with the time-domain model, as xarray Datasets (units and long_name on every variable)."""

from __future__ import annotations

import csv
import dataclasses
import multiprocessing
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr

from ..energy import energy_per_unit_damping, pad_dissipation
from ..moving import DEFAULT_NUMERICS, solve
from ..parameters import Track, Wheel, with_parameters
from .solver import CI_TRANSIENT, TransientNumerics, solve_transient

RAILFE_CSV = Path(__file__).resolve().parents[2] / "tests" / "data" / "railfe.csv"
"""railFE peer figures on the nominal track, with their provenance header (source checkout only)."""


def _var(dims, values, units, long_name):
    return xr.Variable(dims, np.asarray(values, dtype=float), {"units": units, "long_name": long_name})


PAD_FD_NUMERICS = dataclasses.replace(DEFAULT_NUMERICS, max_frequency=6000.0, max_harmonics=256)
"""Frequency-domain truncations for the reference pad dissipation: the pad sees the rail's velocity step
as the Timoshenko shear kink passes the sleeper, whose spectrum decays slowly; with the default 1500 Hz of
contact-force harmonics the pad dissipation is up to 3 % high (80 km/h), with 6000 Hz within 0.1 %."""


def _map(function, arguments, workers: int):
    """``[function(*a) for a in arguments]``, in ``workers`` processes when more than one.

    The studies' time-domain runs are independent, a second or more each, so a pool of spawned
    processes (the solver's compiled kernels come from numba's cache) pays for its start-up.
    """
    arguments = list(arguments)
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ValueError(f"workers = {workers!r} must be an integer >= 1")
    if workers == 1 or len(arguments) < 2:
        return [function(*a) for a in arguments]
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(min(workers, len(arguments)), mp_context=context) as pool:
        return list(pool.map(function, *zip(*arguments)))


def _td(track, wheel, speed, beam, numerics):
    """E_b/c_b, pad dissipation, contact-force extremes, CPU time, time step and periodicity error of one
    time-domain run, and its warnings as (message, category) pairs (a worker process cannot show them)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = solve_transient(track, wheel, speed, beam=beam, numerics=numerics)
    f = s.contact_force[s.window]
    a, b = s.window_halves
    return (s.energy_per_unit_damping, s.window_pad, f.min(), f.max(), s.cpu_time, s.time[1],
            abs(a - b) / abs(a + b) * 2), [(str(w.message), w.category) for w in caught]


def _fd_td(track, wheel, speed, beam, numerics):
    """:func:`_fd` then :func:`_td` of one case, as one row of values, and the run's warnings."""
    values, caught = _td(track, wheel, speed, beam, numerics)
    return (*_fd(track, wheel, speed, beam), *values), caught


def _runs(function, cases, workers):
    """``function`` (:func:`_td` or :func:`_fd_td`) of each case (arguments), the runs' warnings shown
    here; an array, a row of values per case."""
    runs = _map(function, cases, workers)
    for _, caught in runs:
        for message, category in caught:
            warnings.warn(message, category, stacklevel=3)
    return np.array([values for values, _ in runs])


def _fd(track, wheel, speed, beam):
    t0 = time.process_time()
    sol = solve(track, wheel, speed, beam=beam)
    e = energy_per_unit_damping(sol)
    f = sol.contact_force_history(np.linspace(0, sol.period, 512, endpoint=False))
    cpu = time.process_time() - t0
    pad = pad_dissipation(solve(track, wheel, speed, beam=beam, numerics=PAD_FD_NUMERICS))
    return e, pad, f.min(), f.max(), cpu


def compare_domains(track: Track, wheel: Wheel, speeds_kmh, *, beams=("timoshenko", "euler"),
                    ballast_stiffness=(None,), numerics: TransientNumerics = CI_TRANSIENT,
                    workers: int = 1) -> xr.Dataset:
    """Frequency- against time-domain E_b/c_b, contact-force range and CPU time per case.

    Dims: beam, ballast_stiffness (N/m; None keeps the track's), speed_kmh. ``workers``: processes
    for the time-domain runs (CPU times are each run's own).
    """
    kbs = [track.ballast_stiffness if k is None else float(k) for k in ballast_stiffness]
    shape = (len(beams), len(kbs), len(speeds_kmh))
    cases = [(with_parameters(track, wheel, ballast_stiffness=kb), kmh / 3.6, beam)
             for beam in beams for kb in kbs for kmh in speeds_kmh]
    runs = _runs(_fd_td, [(*tw, v, beam, numerics) for tw, v, beam in cases], workers).reshape(*shape, -1)
    fd, td = runs[..., :5], runs[..., 5:]  # the five values of _fd, then those of _td
    out = {"e_fd": fd[..., 0], "pad_fd": fd[..., 1], "fmin_fd": fd[..., 2], "fmax_fd": fd[..., 3],
           "cpu_fd": fd[..., 4], "e_td": td[..., 0], "pad_td": td[..., 1], "fmin_td": td[..., 2],
           "fmax_td": td[..., 3], "cpu_td": td[..., 4], "halves": td[..., 6]}
    dims = ("beam", "ballast_stiffness", "speed_kmh")
    e = "energy per unit ballast damping per passage E_b/c_b"
    ds = xr.Dataset(
        {"energy_fd": _var(dims, out["e_fd"], "m2 s-1", f"{e}, frequency domain"),
         "energy_td": _var(dims, out["e_td"], "m2 s-1", f"{e}, time domain"),
         "relative_difference": _var(dims, out["e_td"] / out["e_fd"] - 1, "1",
                                     "time- over frequency-domain E_b/c_b minus 1"),
         "pad_fd": _var(dims, out["pad_fd"], "J", "railpad dissipation per passage, frequency domain"),
         "pad_td": _var(dims, out["pad_td"], "J", "railpad dissipation per passage, time domain"),
         "contact_force_min_fd": _var(dims, out["fmin_fd"], "N", "minimum contact force, frequency domain"),
         "contact_force_max_fd": _var(dims, out["fmax_fd"], "N", "maximum contact force, frequency domain"),
         "contact_force_min_td": _var(dims, out["fmin_td"], "N", "minimum contact force, time domain"),
         "contact_force_max_td": _var(dims, out["fmax_td"], "N", "maximum contact force, time domain"),
         "cpu_fd": _var(dims, out["cpu_fd"], "s", "CPU time per case, frequency domain"),
         "cpu_td": _var(dims, out["cpu_td"], "s", "CPU time per case, time domain"),
         "periodicity_error": _var(dims, out["halves"], "1",
                                   "relative difference of E_b/c_b between the two halves of the window")},
        coords={"beam": ("beam", list(beams), {"units": "1", "long_name": "beam theory"}),
                "ballast_stiffness": ("ballast_stiffness", kbs,
                                      {"units": "N m-1", "long_name": "ballast stiffness k_b"}),
                "speed_kmh": ("speed_kmh", [float(v) for v in speeds_kmh],
                              {"units": "km h-1", "long_name": "train speed"})})
    return ds


def convergence(track: Track, wheel: Wheel, speed_kmh: float, *, elements_per_bay=(3, 6, 12, 24),
                time_steps=(1.6e-4, 8e-5, 4e-5, 2e-5), contact_paths=("spread", "point"),
                numerics: TransientNumerics = CI_TRANSIENT, beam: str = "timoshenko",
                workers: int = 1) -> xr.Dataset:
    """E_b/c_b, pad dissipation and contact-force extremes against element size and against time step.

    For each contact path; the element study keeps ``numerics.time_step``, the
    time-step study keeps ``numerics.elements_per_bay`` (the step used is at
    most h / (v ``numerics.min_steps_per_element``)). The frequency-domain
    references (pad dissipation with :data:`PAD_FD_NUMERICS`) are included.
    ``workers``: processes for the time-domain runs.
    """
    by_h = [[dataclasses.replace(numerics, elements_per_bay=int(n), contact_path=c) for n in elements_per_bay]
            for c in contact_paths]
    by_dt = [[dataclasses.replace(numerics, time_step=float(d), contact_path=c) for d in time_steps]
             for c in contact_paths]
    unique = list(dict.fromkeys(nm for grid in (by_h, by_dt) for row in grid for nm in row))  # shared cases once
    unique.sort(key=lambda nm: -nm.elements_per_bay / nm.time_step)  # the costliest first: the workers finish together
    done = dict(zip(unique, _runs(_td, [(track, wheel, speed_kmh / 3.6, beam, nm) for nm in unique], workers)))
    by_h, by_dt = (np.array([[done[nm][:6] for nm in row] for row in grid]) for grid in (by_h, by_dt))
    data = {}
    for tag, dim, arr in (("h", "elements_per_bay", by_h), ("dt", "time_step", by_dt)):
        for col, (name, units, long_name) in enumerate((
                ("energy", "m2 s-1", "E_b/c_b per passage"), ("pad", "J", "railpad dissipation per passage"),
                ("contact_force_min", "N", "minimum contact force"),
                ("contact_force_max", "N", "maximum contact force"),
                ("cpu", "s", "CPU time"), ("step", "s", "time step used"))):
            data[f"{name}_{tag}"] = _var(("contact_path", dim), arr[:, :, col], units,
                                         f"{long_name} against {dim.replace('_', ' ')}")
    fd = solve(track, wheel, speed_kmh / 3.6, beam=beam)
    fine = solve(track, wheel, speed_kmh / 3.6, beam=beam, numerics=PAD_FD_NUMERICS)
    f_fine = fine.contact_force_history(np.linspace(0, fd.period, 2048, endpoint=False))
    data.update(
        energy_ref=_var((), energy_per_unit_damping(fd), "m2 s-1", "E_b/c_b per passage, frequency domain"),
        pad_ref=_var((), pad_dissipation(fine), "J", "railpad dissipation per passage, frequency domain"),
        contact_force_min_ref=_var((), f_fine.min(), "N", "minimum contact force, frequency domain"),
        contact_force_max_ref=_var((), f_fine.max(), "N", "maximum contact force, frequency domain"))
    return xr.Dataset(data, coords={
        "contact_path": ("contact_path", list(contact_paths), {"units": "1", "long_name": "contact path"}),
        "elements_per_bay": ("elements_per_bay", list(elements_per_bay),
                             {"units": "1", "long_name": "rail elements per sleeper bay"}),
        "time_step": ("time_step", list(time_steps), {"units": "s", "long_name": "largest time step"})})


def railfe_figures(path=RAILFE_CSV) -> dict:
    """railFE's figures as {(quantity, beam, position, speed_kmh): value}; {} when the file is absent."""
    path = Path(path)
    if not path.exists():
        return {}
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    return {(r["quantity"], r["beam"], r["position"], float(r["speed_kmh"]) if r["speed_kmh"] else None):
            float(r["value"]) for r in rows}


def railfe_limitations(path=RAILFE_CSV) -> str:
    """The provenance and stated limitations (the header) of the railFE figures."""
    path = Path(path)
    if not path.exists():
        return ""
    return " ".join(line.lstrip("# ").strip() for line in open(path) if line.startswith("#"))


def contact_laws(track: Track, wheel: Wheel, speeds_kmh, *, ballast_stiffness=(None,), irregularity=None,
                 numerics: TransientNumerics = CI_TRANSIENT, beam: str = "timoshenko") -> xr.Dataset:
    """Linearised against Hertz contact: E_b/c_b, contact-force range and loss of contact.

    Dims: contact ("linear", "hertz"), ballast_stiffness (N/m), speed_kmh.
    """
    contacts = ("linear", "hertz")
    kbs = [track.ballast_stiffness if k is None else float(k) for k in ballast_stiffness]
    arr = np.empty((4, len(contacts), len(kbs), len(speeds_kmh)))
    for j, kb in enumerate(kbs):
        tr, wh = with_parameters(track, wheel, ballast_stiffness=kb)
        for i, contact in enumerate(contacts):
            for k, kmh in enumerate(speeds_kmh):
                s = solve_transient(tr, wh, kmh / 3.6, beam=beam, contact=contact, irregularity=irregularity,
                                    numerics=numerics, warn=contact == "linear" and irregularity is None)
                f = s.contact_force[s.window]
                arr[:, i, j, k] = s.energy_per_unit_damping, f.min(), f.max(), s.loss_of_contact
    dims = ("contact", "ballast_stiffness", "speed_kmh")
    return xr.Dataset(
        {"energy": _var(dims, arr[0], "m2 s-1", "E_b/c_b per passage"),
         "contact_force_min": _var(dims, arr[1], "N", "minimum contact force"),
         "contact_force_max": _var(dims, arr[2], "N", "maximum contact force"),
         "loss_of_contact": _var(dims, arr[3], "1", "fraction of time without contact")},
        coords={"contact": ("contact", list(contacts), {"units": "1", "long_name": "contact law"}),
                "ballast_stiffness": ("ballast_stiffness", kbs,
                                      {"units": "N m-1", "long_name": "ballast stiffness k_b"}),
                "speed_kmh": ("speed_kmh", [float(v) for v in speeds_kmh],
                              {"units": "km h-1", "long_name": "train speed"})})


def irregularity_sweep(track: Track, wheel: Wheel, speed_kmh: float, wavelengths, amplitudes, *,
                       contact: str = "hertz", numerics: TransientNumerics = CI_TRANSIENT,
                       beam: str = "timoshenko") -> xr.Dataset:
    """E_b/c_b and contact-force range against harmonic irregularity wavelength and amplitude."""
    from .irregularity import HarmonicIrregularity

    arr = np.empty((4, len(wavelengths), len(amplitudes)))
    smooth = None
    for i, lam in enumerate(wavelengths):
        for j, amp in enumerate(amplitudes):
            if amp == 0 and smooth is not None:
                arr[:, i, j] = smooth
                continue
            s = solve_transient(track, wheel, speed_kmh / 3.6, beam=beam, contact=contact, numerics=numerics,
                                irregularity=HarmonicIrregularity(lam, amp) if amp > 0 else None, warn=False)
            f = s.contact_force[s.window]
            arr[:, i, j] = s.energy_per_unit_damping, f.min(), f.max(), s.loss_of_contact
            if amp == 0:
                smooth = arr[:, i, j].copy()
    dims = ("wavelength", "amplitude")
    return xr.Dataset(
        {"energy": _var(dims, arr[0], "m2 s-1", "E_b/c_b per passage (window mean)"),
         "contact_force_min": _var(dims, arr[1], "N", "minimum contact force"),
         "contact_force_max": _var(dims, arr[2], "N", "maximum contact force"),
         "loss_of_contact": _var(dims, arr[3], "1", "fraction of time without contact")},
        coords={"wavelength": ("wavelength", [float(x) for x in wavelengths],
                               {"units": "m", "long_name": "irregularity wavelength"}),
                "amplitude": ("amplitude", [float(x) for x in amplitudes],
                              {"units": "m", "long_name": "irregularity amplitude"})})


def design_ranking(track: Track, wheel: Wheel, speed_kmh: float, levels: dict, *, irregularity=None,
                   contact: str = "hertz", numerics: TransientNumerics = CI_TRANSIENT,
                   beam: str = "timoshenko") -> xr.Dataset:
    """E_b/c_b of one-at-a-time design variants, smooth (frequency domain) and uneven (time domain).

    ``levels``: parameter name -> (lower, upper) values, SI units. Returns the
    relative change from the nominal design for each (parameter, level).
    """
    names = list(levels)
    base_s = energy_per_unit_damping(solve(track, wheel, speed_kmh / 3.6, beam=beam))

    def uneven(tr, wh):
        return solve_transient(tr, wh, speed_kmh / 3.6, beam=beam, contact=contact, irregularity=irregularity,
                               numerics=numerics, warn=False).energy_per_unit_damping

    base_u = uneven(track, wheel)
    smooth, rough = np.empty((len(names), 2)), np.empty((len(names), 2))
    for i, name in enumerate(names):
        for j, value in enumerate(levels[name]):
            tr, wh = with_parameters(track, wheel, **{name: value})
            smooth[i, j] = energy_per_unit_damping(solve(tr, wh, speed_kmh / 3.6, beam=beam)) / base_s - 1
            rough[i, j] = uneven(tr, wh) / base_u - 1
    dims = ("parameter", "level")
    return xr.Dataset(
        {"change_smooth": _var(dims, smooth, "1", "relative change of E_b/c_b, smooth rail (frequency domain)"),
         "change_uneven": _var(dims, rough, "1", "relative change of E_b/c_b, uneven rail (time domain)"),
         "nominal_smooth": _var((), base_s, "m2 s-1", "nominal E_b/c_b, smooth rail"),
         "nominal_uneven": _var((), base_u, "m2 s-1", "nominal E_b/c_b, uneven rail")},
        coords={"parameter": ("parameter", names, {"units": "1", "long_name": "design parameter"}),
                "level": ("level", ["lower", "upper"], {"units": "1", "long_name": "Table 1 level"})})


def transition_profiles(track: Track, wheel: Wheel, speeds_kmh, before: float, after: float, *,
                        ramp_lengths=(0.0,), start: float = -9.0, stop: float = 6.0,
                        numerics: TransientNumerics = CI_TRANSIENT, beam: str = "timoshenko") -> xr.Dataset:
    """Energy dissipated per sleeper along a ballast-stiffness transition at x = 0.

    Dims: ramp_length (m), speed_kmh, sleeper position x (m); the energies of
    sleepers the wheel passed fully (x in [start + run-in, stop - 3 l_s]) only.
    """
    from .model import BallastTransition

    runs = {}
    for r in ramp_lengths:
        for v in speeds_kmh:
            s = solve_transient(track, wheel, v / 3.6, beam=beam, numerics=numerics, start=start, stop=stop,
                                ballast_stiffness=BallastTransition(before, after, 0.0, float(r)))
            runs[r, v] = s
    s0 = next(iter(runs.values()))
    x = s0.sleeper_x
    keep = (x >= s0.position[s0.window.start]) & (x <= stop - 3 * track.sleeper_spacing)
    arr = np.array([[runs[r, v].sleeper_energy_per_unit_damping[keep] for v in speeds_kmh] for r in ramp_lengths])
    kb = np.array([runs[r, speeds_kmh[0]].ballast_stiffness[keep] for r in ramp_lengths])
    return xr.Dataset(
        {"energy": _var(("ramp_length", "speed_kmh", "x"), arr, "m2 s-1", "E_b/c_b of each sleeper per passage"),
         "ballast_stiffness": _var(("ramp_length", "x"), kb, "N m-1", "ballast stiffness of each sleeper")},
        coords={"ramp_length": ("ramp_length", [float(r) for r in ramp_lengths],
                                {"units": "m", "long_name": "length of the stiffness ramp"}),
                "speed_kmh": ("speed_kmh", [float(v) for v in speeds_kmh],
                              {"units": "km h-1", "long_name": "train speed"}),
                "x": ("x", x[keep], {"units": "m", "long_name": "sleeper position (transition at 0)"})})


def hanging_sleeper_profiles(track: Track, wheel: Wheel, speed_kmh: float, gaps, *, position: float = 0.0,
                             start: float = -6.0, stop: float = 6.0, numerics: TransientNumerics = CI_TRANSIENT,
                             beam: str = "timoshenko") -> xr.Dataset:
    """Energy dissipated per sleeper near one hanging sleeper, against its gap.

    Dims: gap (m; the uniform track is solved as well, as ``energy_uniform``),
    sleeper position x (m); the sleepers the wheel passed fully only.
    """
    from .model import HangingSleeper

    def run(hanging):
        return solve_transient(track, wheel, speed_kmh / 3.6, beam=beam, numerics=numerics, start=start,
                               stop=stop, hanging_sleepers=hanging)

    uniform = run(())
    runs = [run((HangingSleeper(position, float(g)),)) for g in gaps]
    x = uniform.sleeper_x
    keep = (x >= uniform.position[uniform.window.start]) & (x <= stop - 3 * track.sleeper_spacing)
    energy = np.array([s.sleeper_energy_per_unit_damping[keep] for s in runs])
    fmax = [s.contact_force[s.window].max() for s in runs]
    residual = [s.energy_residual for s in runs]
    return xr.Dataset(
        {"energy": _var(("gap", "x"), energy, "m2 s-1", "E_b/c_b of each sleeper per passage"),
         "energy_uniform": _var(("x",), uniform.sleeper_energy_per_unit_damping[keep], "m2 s-1",
                                "E_b/c_b of each sleeper per passage, no hanging sleeper"),
         "contact_force_max": _var(("gap",), fmax, "N", "maximum contact force"),
         "energy_residual": _var(("gap",), residual, "1", "energy-balance residual over the work done")},
        coords={"gap": ("gap", [float(g) for g in gaps], {"units": "m", "long_name": "gap under the sleeper"}),
                "x": ("x", x[keep], {"units": "m", "long_name": "sleeper position (hanging sleeper at "
                                                           f"{position:g} m)"})},
        attrs={"speed_kmh": float(speed_kmh), "hanging_sleeper_position": float(position)})


def random_irregularity_runs(track: Track, wheel: Wheel, speed_kmh: float, seeds, *, contact: str = "hertz",
                             profile=None, numerics: TransientNumerics = CI_TRANSIENT,
                             beam: str = "timoshenko") -> xr.Dataset:
    """E_b/c_b over the measured window for random profiles of one PSD, one run per seed.

    ``profile``: a :class:`RandomIrregularity` whose seed is replaced (default:
    the FRA class 6 PSD over 0.1-3 m). The smooth rail is solved as well
    (``energy_smooth``). Dims: seed.
    """
    from .irregularity import RandomIrregularity

    base = RandomIrregularity() if profile is None else profile
    smooth = solve_transient(track, wheel, speed_kmh / 3.6, beam=beam, contact=contact, numerics=numerics,
                             warn=False)
    arr = np.empty((5, len(seeds)))
    for i, seed in enumerate(seeds):
        r = dataclasses.replace(base, seed=int(seed))
        s = solve_transient(track, wheel, speed_kmh / 3.6, beam=beam, contact=contact, irregularity=r,
                            numerics=numerics, warn=False)
        f = s.contact_force[s.window]
        arr[:, i] = s.energy_per_unit_damping, f.min(), f.max(), s.loss_of_contact, r.rms
    return xr.Dataset(
        {"energy": _var(("seed",), arr[0], "m2 s-1", "E_b/c_b per passage (window mean)"),
         "contact_force_min": _var(("seed",), arr[1], "N", "minimum contact force"),
         "contact_force_max": _var(("seed",), arr[2], "N", "maximum contact force"),
         "loss_of_contact": _var(("seed",), arr[3], "1", "fraction of time without contact"),
         "profile_rms": _var(("seed",), arr[4], "m", "root-mean-square of the irregularity"),
         "energy_smooth": _var((), smooth.energy_per_unit_damping, "m2 s-1", "E_b/c_b per passage, smooth rail")},
        coords={"seed": ("seed", [int(s) for s in seeds], {"units": "1", "long_name": "seed of the phases"})},
        attrs={"speed_kmh": float(speed_kmh), "contact": contact, "min_wavelength": base.min_wavelength,
               "max_wavelength": base.max_wavelength, "components": base.components})
