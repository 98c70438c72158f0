"""Command line: ``trackdeg energy``, ``trackdeg stiffness`` (JSON output) and ``trackdeg sweep`` (NetCDF)."""

from __future__ import annotations

import argparse
import json
import sys
import warnings

from .energy import energy_per_unit_damping
from .moving import solve
from .parameters import NOMINAL_TRACK, NOMINAL_WHEEL, parameters_dict, with_parameters
from .rail import BEAMS
from .stiffness import static_stiffness


def _assignment(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"--set expects NAME=VALUE, got {text!r}")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--set {name}: {value!r} is not a number (SI units)") from None


def _parser():
    p = argparse.ArgumentParser(prog="trackdeg", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    for name, helptext in (("energy", "ballast dissipation per wheel passage"),
                           ("stiffness", "static track stiffness")):
        s = sub.add_parser(name, help=helptext)
        s.add_argument("--beam", choices=BEAMS, default="timoshenko")
        s.add_argument("--set", type=_assignment, action="append", default=[], metavar="NAME=VALUE",
                       help="set a track or wheel parameter, SI units (e.g. ballast_stiffness=100e6)")
        s.add_argument("--json", action="store_true", help="print JSON (the only output format)")
        if name == "energy":
            s.add_argument("--speed-kmh", type=float, nargs="+", required=True, help="train speeds, km/h")
    _add_sweep_parser(sub)
    _add_transient_parser(sub)
    return p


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


def _add_sweep_parser(sub):
    from .design_space import OUTPUTS

    s = sub.add_parser(
        "sweep", help="design-space sweep over a grid of parameters, to NetCDF (resumable)",
        description="Evaluate the outer product of the swept values in parallel (Dask) and write "
                    "a NetCDF file whose variable energy_per_unit_damping has one dimension per swept "
                    "quantity. Finished chunks are kept in OUTPUT.parts, so rerunning the same command "
                    "after an interruption resumes it.")
    s.add_argument("--beam", choices=BEAMS, default="timoshenko")
    s.add_argument("--speed-kmh", type=_range, required=True, metavar="START:STOP:COUNT",
                   help="train speeds in km/h: START:STOP:COUNT (both ends included), a list a,b,c or one value")
    s.add_argument("--set", type=_assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="fix a track or wheel parameter, SI units (e.g. pad_stiffness=200e6)")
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
                   help="discard the chunks of a different, unfinished sweep found in OUTPUT.parts")
    progress = s.add_mutually_exclusive_group()
    progress.add_argument("--progress", dest="progress", action="store_true", default=None,
                          help="always show a progress bar (default: only in a terminal)")
    progress.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")


def _run_sweep(args) -> dict:
    from .design_space import sweep

    fixed, swept = dict(args.set), dict(args.set_range)
    names = [n for n, _ in args.set] + [n for n, _ in args.set_range]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"parameter(s) {repeated} given more than once (--set / --set-range)")
    if {"speed", "speed_kmh"} & set(names):
        raise ValueError("give the speed with --speed-kmh, not --set/--set-range")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} must be >= 1")
    track, wheel = with_parameters(NOMINAL_TRACK, NOMINAL_WHEEL, **fixed)
    outputs = ["energy_per_unit_damping"] + [o for o in args.output_variable if o != "energy_per_unit_damping"]
    client = args.scheduler
    if client is None and args.workers == 1:
        client = "serial"
    ds = sweep(track, wheel, speed_kmh=args.speed_kmh, outputs=outputs, beam=args.beam, client=client,
               n_workers=args.workers, chunk_size=args.chunk_size, store=args.output,
               overwrite=args.overwrite, progress=args.progress, **swept)
    e = ds["energy_per_unit_damping"]
    return {"beam": args.beam, "output": str(args.output), "dims": dict(e.sizes), "cases": int(e.size),
            "energy_per_unit_damping_range": [float(e.min()), float(e.max())],
            "error_estimate_max": float(ds["error_estimate"].max()),
            "parameters": {k: v for k, v in parameters_dict(track, wheel).items() if k not in swept}}


def _irregularity(text: str):
    """WAVELENGTH_M:AMPLITUDE_M of a harmonic rail irregularity."""
    parts = text.split(":")
    try:
        wavelength, amplitude = (float(x) for x in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--irregularity expects WAVELENGTH_M:AMPLITUDE_M (two numbers in m), got {text!r}") from None
    return wavelength, amplitude


def _add_transient_parser(sub):
    from .transient import CONTACTS

    s = sub.add_parser(
        "transient", help="time-domain model: one wheel passage (finite-element rail, Newmark)",
        description="Run the wheel over a finite rail on discrete supports in the time domain and print "
                    "E_b/c_b of the steady state, the contact-force range and the loss-of-contact fraction.")
    s.add_argument("--speed-kmh", type=float, required=True, help="train speed, km/h")
    s.add_argument("--beam", choices=BEAMS, default="timoshenko")
    s.add_argument("--contact", choices=CONTACTS, default="linear",
                   help="linearised Hertz spring, or the Hertz law with loss of contact")
    s.add_argument("--irregularity", type=_irregularity, default=None, metavar="WAVELENGTH_M:AMPLITUDE_M",
                   help="harmonic rail irregularity, wavelength and amplitude in m (e.g. 0.6:50e-6)")
    s.add_argument("--set", type=_assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="set a track or wheel parameter, SI units (e.g. ballast_stiffness=100e6)")
    s.add_argument("--json", action="store_true", help="print JSON (the only output format)")


def _run_transient(args) -> dict:
    import dataclasses
    import math

    from .transient import DEFAULT_TRANSIENT, HarmonicIrregularity, solve_transient

    v_kmh = args.speed_kmh
    if not (math.isfinite(v_kmh) and v_kmh > 0):
        raise ValueError(f"--speed-kmh {v_kmh:g} is out of range: it must be > 0 km/h")
    track, wheel = with_parameters(NOMINAL_TRACK, NOMINAL_WHEEL, **dict(args.set))
    profile = None if args.irregularity is None else HarmonicIrregularity(*args.irregularity)
    sol = solve_transient(track, wheel, v_kmh / 3.6, beam=args.beam, contact=args.contact,
                          irregularity=profile)
    values = {"energy_per_unit_damping": sol.energy_per_unit_damping,
              "contact_force_min": float(sol.contact_force[sol.window].min()),
              "contact_force_max": float(sol.contact_force[sol.window].max()),
              "loss_of_contact": sol.loss_of_contact}
    bad = [k for k, x in values.items() if not math.isfinite(x)]
    if bad:
        raise ValueError(f"the time integration gave non-finite {bad}; check the parameters")
    return {"beam": args.beam, "contact": args.contact, "speed_kmh": v_kmh, **values,
            "irregularity": None if profile is None else {"wavelength": profile.wavelength,
                                                          "amplitude": profile.amplitude},
            "energy_balance_residual": sol.energy_residual, "cpu_time": sol.cpu_time,
            "parameters": parameters_dict(track, wheel),
            "numerics": {**dataclasses.asdict(DEFAULT_TRANSIENT), "time_step_used": float(sol.time[1])}}


def run(argv=None) -> dict:
    """Parse ``argv`` and return the result dict (raises ValueError on bad input)."""
    args = _parser().parse_args(argv)
    if args.command == "sweep":
        return _run_sweep(args)
    if args.command == "transient":
        return _run_transient(args)
    track, wheel = with_parameters(NOMINAL_TRACK, NOMINAL_WHEEL, **dict(args.set))
    out = {"beam": args.beam}
    if args.command == "energy":
        e = [energy_per_unit_damping(solve(track, wheel, kmh / 3.6, beam=args.beam)) for kmh in args.speed_kmh]
        out.update(speed_kmh=args.speed_kmh, energy_per_unit_damping=e,
                   energy=[x * track.ballast_damping for x in e])
    else:
        out["static_stiffness"] = {
            "above_sleeper": static_stiffness(track, 0.0, beam=args.beam),
            "midspan": static_stiffness(track, track.sleeper_spacing / 2, beam=args.beam)}
    out["parameters"] = parameters_dict(track, wheel)
    return out


def main(argv=None) -> int:
    """Entry point: print JSON, or the validation message and exit status 2."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            result = run(argv)
    except ValueError as exc:
        print(f"trackdeg: error: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
