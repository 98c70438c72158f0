"""Track and wheel parameters: validated, frozen, SI units.

All quantities are per rail: the sleeper mass is half a sleeper, the load is one
wheel's (Sadri & Steenbergen 2018, Section 3 and Table 1).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

STEEL_YOUNGS_MODULUS = 210e9
"""Young's modulus of rail steel, Pa (paper, Section 3)."""
STEEL_POISSON_RATIO = 0.3
STEEL_DENSITY = 7850.0
"""Density of rail steel, kg/m^3."""
GRAVITY = 9.81


def _check_positive(name, value, unit, allow_zero=False):
    """Raise ValueError unless ``value`` is a finite positive (or zero) number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {unit}; got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite (in {unit}); got {value!r}")
    if x < 0 or (x == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} = {value!r} {unit} is out of range: it must be {bound} {unit}")


def _check_fields(obj, units, allow_zero=()):
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.name in units and value is not None:
            _check_positive(f.name, value, units[f.name], f.name in allow_zero)


TRACK_UNITS = {
    "bending_stiffness": "N m^2",
    "mass_per_length": "kg/m",
    "shear_coefficient": "1",
    "youngs_modulus": "Pa",
    "shear_modulus": "Pa",
    "density": "kg/m^3",
    "pad_stiffness": "N/m",
    "pad_damping": "N s/m",
    "sleeper_mass": "kg",
    "sleeper_spacing": "m",
    "ballast_stiffness": "N/m",
    "ballast_damping": "N s/m",
}
WHEEL_UNITS = {"wheel_mass": "kg", "wheel_load": "N", "contact_stiffness": "N/m"}
UNITS = {**TRACK_UNITS, **WHEEL_UNITS}
"""SI unit of every parameter name of :class:`Track` and :class:`Wheel`."""


@dataclass(frozen=True)
class Track:
    """A rail on discrete, periodic supports: railpad, rigid sleeper, ballast.

    Parameters
    ----------
    bending_stiffness : float
        Rail bending stiffness EI, N m^2.
    mass_per_length : float
        Rail mass per unit length rho*A, kg/m.
    shear_coefficient : float
        Timoshenko shear coefficient kappa, dimensionless (0.34 in the paper).
    youngs_modulus, shear_modulus : float
        Rail steel E and G, Pa. With ``density`` they give the cross-section
        area A = rho*A / rho and second moment I = EI / E that the Timoshenko
        beam needs (shear stiffness kappa*A*G, rotary inertia rho*I).
    density : float
        Rail steel density rho, kg/m^3.
    pad_stiffness, pad_damping : float
        Railpad Kelvin-Voigt stiffness k_p (N/m) and damping c_p (N s/m).
    sleeper_mass : float
        Mass of the rigid sleeper per rail (half a sleeper) M_s, kg.
    sleeper_spacing : float
        Distance between sleepers l_s, m.
    ballast_stiffness, ballast_damping : float
        Ballast/subgrade Kelvin-Voigt stiffness k_b (N/m) and damping c_b (N s/m).
    name : str
        A label; not used in computations.
    """

    bending_stiffness: float = 4.25e6
    mass_per_length: float = 54.4
    shear_coefficient: float = 0.34
    youngs_modulus: float = STEEL_YOUNGS_MODULUS
    shear_modulus: float = STEEL_YOUNGS_MODULUS / (2 * (1 + STEEL_POISSON_RATIO))
    density: float = STEEL_DENSITY
    pad_stiffness: float = 1000e6
    pad_damping: float = 30e3
    sleeper_mass: float = 142.5
    sleeper_spacing: float = 0.6
    ballast_stiffness: float = 50e6
    ballast_damping: float = 55e3
    name: str = field(default="nominal", compare=False)

    def __post_init__(self):
        _check_fields(self, TRACK_UNITS, allow_zero=("pad_damping", "ballast_damping"))

    @property
    def area(self) -> float:
        """Rail cross-section area A = rho*A / rho, m^2."""
        return self.mass_per_length / self.density

    @property
    def second_moment(self) -> float:
        """Rail second moment of area I = EI / E, m^4."""
        return self.bending_stiffness / self.youngs_modulus

    @property
    def shear_stiffness(self) -> float:
        """Timoshenko shear stiffness kappa*A*G, N."""
        return self.shear_coefficient * self.area * self.shear_modulus

    @property
    def rotary_inertia(self) -> float:
        """Rotary inertia per length rho*I, kg m."""
        return self.density * self.second_moment

    @property
    def support_static_stiffness(self) -> float:
        """Pad and ballast in series, k_p k_b / (k_p + k_b), N/m (eq 49)."""
        kp, kb = self.pad_stiffness, self.ballast_stiffness
        return kp * kb / (kp + kb)


def hertz_stiffness(wheel_load: float) -> float:
    """Linearised Hertz contact stiffness k_H = (3e22 Q)^(1/3), N/m.

    Paper, Section 3 (ref. [37]); the extraction prints the cube root over the
    constant only, which is dimensionally wrong (see the book's notes).

    Parameters
    ----------
    wheel_load : float
        Static wheel load Q, N.
    """
    _check_positive("wheel_load", wheel_load, "N")
    return (3e22 * wheel_load) ** (1.0 / 3.0)


@dataclass(frozen=True)
class Wheel:
    """The moving unsprung wheel mass and its contact spring.

    Parameters
    ----------
    wheel_mass : float
        Unsprung mass per wheel m_w, kg.
    wheel_load : float
        Static wheel load Q (half the axle load), N.
    contact_stiffness : float or None
        Linearised Hertz stiffness k_H, N/m; ``None`` derives it from the wheel
        load with :func:`hertz_stiffness`.
    """

    wheel_mass: float = 900.0
    wheel_load: float = 100e3
    contact_stiffness: float | None = None

    def __post_init__(self):
        _check_fields(self, WHEEL_UNITS)
        if self.contact_stiffness is None:
            object.__setattr__(self, "contact_stiffness", hertz_stiffness(self.wheel_load))


NOMINAL_TRACK = Track()
"""The paper's nominal track (Table 1 as reconstructed in NOTES.md)."""
NOMINAL_WHEEL = Wheel()
"""The paper's nominal wheel: 900 kg unsprung mass, 100 kN static load."""

RAIL_PROFILES = {
    "54E1 (paper)": {"bending_stiffness": 4.25e6, "mass_per_length": 54.4},
    "60E1 (paper)": {"bending_stiffness": 6.11e6, "mass_per_length": 60.34},
    "54E1": {"bending_stiffness": 210e9 * 2337.9e-8, "mass_per_length": 54.77},
    "60E1": {"bending_stiffness": 210e9 * 3038.3e-8, "mass_per_length": 60.21},
}
"""Rail profiles: the values the paper uses (labelled "paper") and the standard
EN 13674-1 section values (I = 2337.9 cm^4 and 3038.3 cm^4)."""

TABLE1 = {
    "sleeper_mass": (50.0, 142.5, 202.0),
    "sleeper_spacing": (0.5, 0.6, 0.7),
    "pad_stiffness": (30e6, 1000e6, 1000e6),
    "pad_damping": (20e3, 30e3, 1970e3),
    "ballast_stiffness": (30e6, 50e6, 200e6),
    "wheel_mass": (600.0, 900.0, 1200.0),
}
"""Table 1 (reconstructed): parameter -> (lower, nominal, upper), SI units.
The rail profile varies from "54E1 (paper)" (nominal) to "60E1 (paper)"."""


def rail_profile(name: str, track: Track = NOMINAL_TRACK) -> Track:
    """Return ``track`` with the rail of profile ``name`` (a key of RAIL_PROFILES)."""
    if name not in RAIL_PROFILES:
        raise ValueError(f"unknown rail profile {name!r}; valid: {sorted(RAIL_PROFILES)}")
    return dataclasses.replace(track, name=name, **RAIL_PROFILES[name])


def with_parameters(track: Track, wheel: Wheel, **values) -> tuple[Track, Wheel]:
    """Return copies of ``track`` and ``wheel`` with named parameters replaced.

    Unknown names raise ValueError listing the valid ones. Replacing the wheel
    load without a contact stiffness re-derives the Hertz stiffness.
    """
    tnames = {f.name for f in dataclasses.fields(Track)} - {"name"}
    wnames = {f.name for f in dataclasses.fields(Wheel)}
    unknown = set(values) - tnames - wnames
    if unknown:
        raise ValueError(
            f"unknown parameter name(s) {sorted(unknown)}; valid: {sorted(tnames | wnames)}"
        )
    t = {k: v for k, v in values.items() if k in tnames}
    w = {k: v for k, v in values.items() if k in wnames}
    if "wheel_load" in w and "contact_stiffness" not in w:
        w["contact_stiffness"] = None
    return dataclasses.replace(track, **t), dataclasses.replace(wheel, **w)


def track_and_wheel(namespace: dict, track: Track = NOMINAL_TRACK,
                    wheel: Wheel = NOMINAL_WHEEL) -> tuple[Track, Wheel]:
    """Track and wheel from the parameter names found in ``namespace``.

    Every key of ``namespace`` that is a :class:`Track` or :class:`Wheel` field
    replaces the value of ``track``/``wheel``; other keys are ignored. This is how
    a chapter's ``parameters`` cell (one variable per physical parameter, SI
    units) becomes validated objects: ``track, wheel = track_and_wheel(globals())``.
    """
    names = {f.name for f in dataclasses.fields(Track)} | {f.name for f in dataclasses.fields(Wheel)}
    names.discard("name")
    return with_parameters(track, wheel, **{k: v for k, v in namespace.items() if k in names})


def parameters_dict(track: Track, wheel: Wheel) -> dict:
    """All parameters of ``track`` and ``wheel`` as a flat dict (SI units)."""
    out = dataclasses.asdict(track)
    out.pop("name")
    out.update(dataclasses.asdict(wheel))
    return out
