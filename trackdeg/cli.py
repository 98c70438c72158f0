"""Command line: ``trackdeg energy``, ``trackdeg stiffness`` (JSON output) and ``trackdeg sweep`` (NetCDF).

Each subcommand is a pair of functions, one adding its arguments and one
running it and returning a JSON-able dict, registered in :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import warnings

from .energy import energy_per_unit_damping
from .moving import DEFAULT_NUMERICS, Numerics, solve
from .parameters import NOMINAL_TRACK, NOMINAL_WHEEL, parameters_dict, with_parameters
from .rail import BEAMS, critical_speed
from .stiffness import static_stiffness

MAX_COUNT = 1_000_000
"""Largest COUNT of a START:STOP:COUNT range."""


class NotFiniteResult(Exception):
    """The model returned NaN or an infinity (the inputs are outside what it can compute)."""


# --------------------------------------------------------------------------- arguments
def _assignment(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: {value!r} is not a number (SI units)") from None


def _numerics_assignment(text: str):
    name, sep, value = text.partition("=")
    name = name.strip()
    fields = {f.name: f for f in dataclasses.fields(Numerics)}
    if not sep or name not in fields:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE with NAME one of {sorted(fields)}; got {text!r}")
    if name == "harmonics" and value.strip().lower() == "none":
        return name, None
    kind = float if name in ("max_frequency", "tolerance") else int
    try:
        return name, kind(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: {value!r} is not {'a number' if kind is float else 'an integer'}"
                                         ) from None


def _range(text: str):
    """START:STOP:COUNT (both ends included) or a comma-separated list of numbers."""
    import numpy as np

    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"range {text!r} must be START:STOP:COUNT")
        try:
            start, stop = float(parts[0]), float(parts[1])
        except ValueError:
            raise argparse.ArgumentTypeError(f"range {text!r}: START and STOP must be numbers") from None
        try:
            count = int(parts[2])
        except ValueError:
            raise argparse.ArgumentTypeError(f"range {text!r}: COUNT must be an integer") from None
        if count < 1 or (count == 1 and start != stop):
            raise argparse.ArgumentTypeError(
                f"range {text!r}: COUNT must be >= 2 (or 1 with START = STOP); both ends are included")
        if count > MAX_COUNT:
            raise argparse.ArgumentTypeError(f"range {text!r}: COUNT must be at most {MAX_COUNT:,}")
        return [float(x) for x in np.linspace(start, stop, count)]
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not START:STOP:COUNT nor a list of numbers") from None
    if not values:
        raise argparse.ArgumentTypeError("empty list of values")
    return values


def _range_assignment(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"--set-range expects NAME=START:STOP:COUNT, got {text!r}")
    return name.strip(), _range(value)


def _design_arguments(s, numerics=True):
    s.add_argument("--beam", choices=BEAMS, default="timoshenko")
    s.add_argument("--set", type=_assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="set a track or wheel parameter, SI units (e.g. ballast_stiffness=100e6)")
    if numerics:
        s.add_argument("--numerics", type=_numerics_assignment, action="append", default=[], metavar="NAME=VALUE",
                       help="set a truncation of trackdeg.Numerics (e.g. max_frequency=3000)")


def _unique(pairs, option):
    names = [n for n, _ in pairs]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"parameter(s) {repeated} given more than once ({option})")
    return dict(pairs)


def _design(args, swept=()):
    fixed = _unique(args.set + [(n, None) for n, _ in swept], "--set / --set-range")
    if {"speed", "speed_kmh"} & set(fixed):
        raise ValueError("give the speed with --speed-kmh, not --set/--set-range")
    track, wheel = with_parameters(NOMINAL_TRACK, NOMINAL_WHEEL, **dict(args.set))
    numerics = DEFAULT_NUMERICS
    if getattr(args, "numerics", None):
        numerics = dataclasses.replace(DEFAULT_NUMERICS, **_unique(args.numerics, "--numerics"))
    return track, wheel, numerics


def _check_speeds_kmh(track, beam, speeds_kmh):
    """Speeds in km/h, refused in km/h: negative, non-finite or at/above the critical speed."""
    v_cr = critical_speed(track, beam) * 3.6
    for kmh in speeds_kmh:
        if not (math.isfinite(kmh) and kmh >= 0):
            raise ValueError(f"speed = {kmh:g} km/h is out of range: it must be finite and >= 0 km/h")
        if kmh >= v_cr:
            raise ValueError(f"speed = {kmh:g} km/h is at or above the critical speed of this track "
                             f"({v_cr:.0f} km/h); valid range: 0 <= speed < {v_cr:.0f} km/h")


# --------------------------------------------------------------------------- subcommands
def _energy_parser(sub):
    s = sub.add_parser("energy", help="ballast dissipation per wheel passage")
    _design_arguments(s)
    s.add_argument("--speed-kmh", type=float, nargs="+", required=True, help="train speeds, km/h")
    s.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # JSON is the only format


def _energy(args) -> dict:
    track, wheel, numerics = _design(args)
    _check_speeds_kmh(track, args.beam, args.speed_kmh)
    e = [energy_per_unit_damping(solve(track, wheel, kmh / 3.6, beam=args.beam, numerics=numerics))
         for kmh in args.speed_kmh]
    return {"beam": args.beam, "speed_kmh": args.speed_kmh, "energy_per_unit_damping": e,
            "energy": [x * track.ballast_damping for x in e], "parameters": parameters_dict(track, wheel),
            "numerics": dataclasses.asdict(numerics)}


def _stiffness_parser(sub):
    s = sub.add_parser("stiffness", help="static track stiffness")
    _design_arguments(s, numerics=False)
    s.add_argument("--json", action="store_true", help=argparse.SUPPRESS)


def _stiffness(args) -> dict:
    track, wheel, _ = _design(args)
    return {"beam": args.beam,
            "static_stiffness": {"above_sleeper": static_stiffness(track, 0.0, beam=args.beam),
                                 "midspan": static_stiffness(track, track.sleeper_spacing / 2, beam=args.beam)},
            "parameters": parameters_dict(track, wheel)}


def _sweep_parser(sub):
    from .sweeps import OUTPUTS

    s = sub.add_parser(
        "sweep", help="design-space sweep over a grid of parameters, to NetCDF (resumable)",
        description="Evaluate the outer product of the swept values in parallel (Dask) and write "
                    "a NetCDF file whose variable energy_per_unit_damping has one dimension per swept "
                    "quantity. Finished chunks are kept in OUTPUT.parts, so rerunning the same command "
                    "after an interruption resumes it (chunks computed by other trackdeg code are "
                    "recomputed). The local cluster listens on localhost without authentication unless "
                    "--tls is given.")
    _design_arguments(s)
    s.add_argument("--speed-kmh", type=_range, required=True, metavar="START:STOP:COUNT",
                   help="train speeds in km/h: START:STOP:COUNT (both ends included), a list a,b,c or one value")
    s.add_argument("--set-range", type=_range_assignment, action="append", default=[],
                   metavar="NAME=START:STOP:COUNT",
                   help="sweep a parameter, SI units (e.g. ballast_stiffness=25e6:205e6:19)")
    s.add_argument("--output-variable", action="append", default=[], choices=sorted(OUTPUTS), metavar="NAME",
                   help="quantity to compute besides energy_per_unit_damping (repeatable): "
                        + ", ".join(sorted(OUTPUTS)))
    s.add_argument("-o", "--output", required=True, help="NetCDF file to write")
    s.add_argument("--scheduler", default=None,
                   help="address of a dask.distributed scheduler (default: a local cluster)")
    s.add_argument("--workers", type=int, default=None, help="local worker processes (default: one per core)")
    s.add_argument("--chunk-size", type=int, default=None, help="cases per task and per stored chunk")
    s.add_argument("--overwrite", action="store_true",
                   help="discard the chunks of a different sweep in OUTPUT.parts and replace an OUTPUT "
                        "that is not this sweep's result")
    s.add_argument("--skip-unsolvable", action="store_true",
                   help="store NaN for unsolvable cases (e.g. supercritical) and go on, instead of refusing")
    s.add_argument("--tls", action="store_true",
                   help="TLS with a temporary certificate between the local cluster's processes")
    progress = s.add_mutually_exclusive_group()
    progress.add_argument("--progress", dest="progress", action="store_true", default=None,
                          help="always show a progress bar (default: only in a terminal)")
    progress.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")


def _sweep(args) -> dict:
    import numpy as np

    from .sweeps import sweep

    swept = _unique(args.set_range, "--set-range")
    track, wheel, numerics = _design(args, args.set_range)
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} must be >= 1")
    outputs = ["energy_per_unit_damping"] + [o for o in args.output_variable if o != "energy_per_unit_damping"]
    client = args.scheduler
    if client is None and args.workers == 1:
        client = "serial"
    ds = sweep(track, wheel, speed_kmh=args.speed_kmh, outputs=outputs, beam=args.beam, numerics=numerics,
               client=client, n_workers=args.workers, chunk_size=args.chunk_size, store=args.output,
               overwrite=args.overwrite, progress=args.progress,
               on_error="nan" if args.skip_unsolvable else "raise", security=True if args.tls else None,
               **swept)
    e = ds["energy_per_unit_damping"].values
    solved = np.isfinite(e)
    return {"beam": args.beam, "output": str(args.output), "dims": dict(ds["energy_per_unit_damping"].sizes),
            "cases": int(e.size), "unsolvable_cases": int(e.size - solved.sum()),
            "energy_per_unit_damping_range": [float(e[solved].min()), float(e[solved].max())] if solved.any()
            else None,
            "error_estimate_max": float(np.nanmax(ds["error_estimate"].values)) if solved.any() else None,
            "error_estimates_max": {str(k): float(np.nanmax(v.values)) if solved.any() else None
                                    for k, v in ds.data_vars.items() if str(k).startswith("error_estimate")},
            "parameters": {k: v for k, v in parameters_dict(track, wheel).items() if k not in swept}}


def _irregularity(text: str):
    """WAVELENGTH_M:AMPLITUDE_M of a harmonic rail irregularity."""
    try:
        wavelength, amplitude = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--irregularity expects WAVELENGTH_M:AMPLITUDE_M (two numbers in m), got {text!r}") from None
    return wavelength, amplitude


def _transient_parser(sub):
    from .transient import CONTACTS

    s = sub.add_parser(
        "transient", help="time-domain model: one wheel passage (finite-element rail, Newmark)",
        description="Run the wheel over a finite rail on discrete supports in the time domain and print "
                    "E_b/c_b of the steady state, the contact-force range and the loss-of-contact fraction.")
    _design_arguments(s, numerics=False)
    s.add_argument("--speed-kmh", type=float, required=True, help="train speed, km/h")
    s.add_argument("--contact", choices=CONTACTS, default="linear",
                   help="linearised Hertz spring, or the Hertz law with loss of contact")
    s.add_argument("--irregularity", type=_irregularity, default=None, metavar="WAVELENGTH_M:AMPLITUDE_M",
                   help="harmonic rail irregularity, wavelength and amplitude in m (e.g. 0.6:50e-6)")
    s.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # JSON is the only format


def _transient(args) -> dict:
    from .transient import DEFAULT_TRANSIENT, HarmonicIrregularity, solve_transient

    track, wheel, _ = _design(args)
    v_kmh = args.speed_kmh
    _check_speeds_kmh(track, args.beam, [v_kmh])
    if v_kmh == 0:
        raise ValueError("speed = 0 km/h is out of range for the time-domain model: it must be > 0 km/h")
    profile = None if args.irregularity is None else HarmonicIrregularity(*args.irregularity)
    sol = solve_transient(track, wheel, v_kmh / 3.6, beam=args.beam, contact=args.contact,
                          irregularity=profile)
    window = sol.contact_force[sol.window]
    return {"beam": args.beam, "contact": args.contact, "speed_kmh": v_kmh,
            "energy_per_unit_damping": sol.energy_per_unit_damping,
            "contact_force_min": float(window.min()), "contact_force_max": float(window.max()),
            "loss_of_contact": sol.loss_of_contact,
            "irregularity": None if profile is None else {"wavelength": profile.wavelength,
                                                          "amplitude": profile.amplitude},
            "energy_balance_residual": sol.energy_residual, "cpu_time": sol.cpu_time,
            "parameters": parameters_dict(track, wheel),
            "numerics": {**dataclasses.asdict(DEFAULT_TRANSIENT), "time_step_used": float(sol.time[1])}}


SUBCOMMANDS = {
    "energy": (_energy_parser, _energy),
    "stiffness": (_stiffness_parser, _stiffness),
    "sweep": (_sweep_parser, _sweep),
    "transient": (_transient_parser, _transient),
}
"""name -> (function adding the subparser, function running it and returning a JSON-able dict)."""


def _parser():
    p = argparse.ArgumentParser(prog="trackdeg", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    for add, _ in SUBCOMMANDS.values():
        add(sub)
    return p


def run(argv=None) -> dict:
    """Parse ``argv`` and return the result dict (raises ValueError on bad input)."""
    args = _parser().parse_args(argv)
    return SUBCOMMANDS[args.command][1](args)


def _not_finite(value, path="result"):
    """The first non-finite number in ``value`` (nested dicts and lists) as ``(path, value)``, or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return path, value
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, item in items:
        found = _not_finite(item, f"{path}[{key!r}]" if isinstance(value, dict) else f"{path}[{key}]")
        if found:
            return found
    return None


def main(argv=None) -> int:
    """Entry point: print JSON; a one-line message and a non-zero status on bad input or interruption."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")  # every warning of trackdeg, once per call
            warnings.filterwarnings("ignore", module="distributed")  # a local cluster's port notices
            warnings.filterwarnings("ignore", category=ResourceWarning)
            result = run(argv)
        bad = _not_finite(result)
        if bad:
            raise NotFiniteResult(f"{bad[0]} = {bad[1]}: the model gives no finite result for these "
                                  "inputs (check their units)")
        text = json.dumps(result, indent=2, allow_nan=False)
    except (ValueError, OSError) as exc:
        print(f"trackdeg: error: {exc}", file=sys.stderr)
        return 2
    except NotFiniteResult as exc:
        print(f"trackdeg: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("trackdeg: interrupted (a sweep keeps its finished chunks: rerun the same command to resume)",
              file=sys.stderr)
        return 130
    try:
        print(text, flush=True)
    except BrokenPipeError:  # the reader went away (e.g. | head): quiet
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
