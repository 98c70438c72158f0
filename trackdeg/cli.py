"""Command line: ``trackdeg energy`` and ``trackdeg stiffness`` (JSON output)."""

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
    return p


def run(argv=None) -> dict:
    """Parse ``argv`` and return the result dict (raises ValueError on bad input)."""
    args = _parser().parse_args(argv)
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
