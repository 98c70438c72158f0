"""Track and wheel parameters: validated, frozen, SI units, described once.

All quantities are per rail: the sleeper mass is half a sleeper, the load is one
wheel's (Sadri & Steenbergen 2018, Section 3 and Table 1).

Every field of :class:`Track` and :class:`Wheel` carries its description in the
dataclass field metadata (a :class:`ParameterInfo`, module
:mod:`trackdeg.parameter_info`: unit, long name, symbol, Table 1 levels,
display scale and plausible range, and the check of a value). :data:`PARAMETERS` collects
them; :data:`UNITS` and :data:`TABLE1` are derived from it, and so are the
NetCDF attributes (:meth:`ParameterInfo.attrs`) and axis labels
(:meth:`ParameterInfo.label`). The nominal track is the field defaults.
"""

from __future__ import annotations

import dataclasses
import functools
import types
from collections.abc import Mapping
from dataclasses import dataclass, field

from .parameter_info import ParameterInfo, allow_implausible, field_info

__all__ = ["NOMINAL_TRACK", "NOMINAL_WHEEL", "PARAMETERS", "RAIL_PROFILES", "STEEL_POISSON_RATIO", "TABLE1",
           "TRACK_PARAMETERS", "UNITS", "WHEEL_PARAMETERS", "ParameterInfo", "Track", "Wheel", "allow_implausible",
           "check_parameter", "hertz_stiffness", "parameter_info", "parameters_dict", "rail_profile",
           "track_and_wheel", "with_parameters"]

_MN = (1e-6, "MN/m")
_KNS = (1e-3, "kN s/m")
_GPA = (1e-9, "GPa")
"""Display scales and units shared by several fields."""


def check_parameter(name: str, value: object, info: ParameterInfo | None = None) -> float:
    """Return ``value`` as a float in the unit of parameter ``name``, or raise ValueError.

    Accepted: real numbers (int, float, NumPy scalars) and strings holding one
    (``"50e6"``, as YAML 1.1 reads an exponent without a dot), converted with
    :func:`float`. Refused, with a message naming the parameter, its unit and
    the valid range: booleans, other strings and types, NaN and infinities,
    values <= 0 (< 0 where zero is allowed) and values outside the plausible
    range (the message suggests the unit slip, e.g. MN/m for N/m). Values are
    quoted as the user gave them.

    Parameters
    ----------
    name : str
        Parameter name, a key of :data:`PARAMETERS` (``"pad_stiffness"``).
    value : object
        The value as given, meant in the parameter's SI unit (:data:`UNITS`).
    info : ParameterInfo, optional
        What the value is checked against (:meth:`ParameterInfo.check`);
        default that of ``name``.

    Returns
    -------
    float
        The value [the parameter's unit].

    Raises
    ------
    ValueError
        For an unknown name or a refused value, in one line.
    """
    return (info or parameter_info(name)).check(value, name)


_DERIVED = {"shear_modulus": ("youngs_modulus", "poisson_ratio"), "contact_stiffness": ("wheel_load",)}
"""Derived-by-default fields and what they are derived from."""


def _validate(obj) -> None:
    """Check and convert every described field of ``obj`` (a frozen dataclass) in place."""
    for name, info in _described_fields(type(obj)):
        value = getattr(obj, name)
        if not (value is None and name in _DERIVED):
            object.__setattr__(obj, name, info.check(value))


@functools.cache
def _described_fields(cls) -> tuple:
    """(name, ParameterInfo) of the fields of dataclass ``cls`` that carry one."""
    return tuple((f.name, dataclasses.replace(f.metadata["info"], name=f.name))
                 for f in dataclasses.fields(cls) if "info" in f.metadata)


STEEL_POISSON_RATIO = 0.3


@dataclass(frozen=True)
class Track:
    """A rail on discrete, periodic supports: railpad, rigid sleeper, ballast.

    Each parameter's unit, name, symbol, Table 1 levels and plausible range are
    in :data:`PARAMETERS`; the defaults are the paper's nominal track (Table 1 as
    reconstructed in the book's notes). Values are converted to float and
    checked (:func:`check_parameter`).

    Parameters
    ----------
    bending_stiffness : float
        Rail bending stiffness EI [N m2].
    mass_per_length : float
        Rail mass per unit length rho*A [kg m-1].
    shear_coefficient : float
        Timoshenko shear coefficient kappa [1] (0.34 in the paper).
    youngs_modulus : float
        Young's modulus of the rail steel E [Pa].
    poisson_ratio : float
        Poisson's ratio of the rail steel nu [1]; gives the default shear modulus.
    shear_modulus : float or None
        Shear modulus of the rail steel G [Pa]; ``None`` (default) derives it,
        G = E / (2 (1 + nu)). It is a field, not a property, so that G can be
        set on its own (the Euler-Bernoulli limit kAG -> infinity, sweeps of G).
        With ``density`` E and G give the area A = rho*A / rho and second moment
        I = EI / E that the Timoshenko beam needs (shear stiffness kappa*A*G,
        rotary inertia rho*I).
    density : float
        Rail steel density rho [kg m-3].
    sleeper_mass : float
        Mass of the rigid sleeper per rail (half a sleeper) M_s [kg].
    sleeper_spacing : float
        Distance between sleepers l_s [m].
    pad_stiffness : float
        Railpad stiffness k_p [N m-1], the spring of the pad's Kelvin-Voigt
        element between rail and sleeper (eq 5).
    pad_damping : float
        Railpad damping c_p [N s m-1], the dashpot of the same element (eq 5).
    ballast_stiffness : float
        Ballast/subgrade stiffness k_b [N m-1] per sleeper and rail, the spring
        under the sleeper (eq 6).
    ballast_damping : float
        Ballast/subgrade damping c_b [N s m-1] per sleeper and rail, the dashpot
        under the sleeper (eq 6); the dissipation indicator of eq (43) is per
        unit c_b.
    name : str
        A label; not used in computations.

    Notes
    -----
    ``dataclasses.replace(track, youngs_modulus=...)`` keeps the shear modulus
    already derived; :func:`with_parameters` derives it again unless it is given.

    References
    ----------
    Sadri, M., Steenbergen, M. (2018). Effects of railway track design on the
    expected degradation: parametric study on energy dissipation. Journal of Sound
    and Vibration 419, 281-301. https://doi.org/10.1016/j.jsv.2018.01.029
    """

    bending_stiffness: float = field(default=4.25e6, metadata=field_info(
        "N m2", "rail bending stiffness", "EI", (1e5, 1e8), display=(1e-6, "MN m²")))
    mass_per_length: float = field(default=54.4, metadata=field_info(
        "kg m-1", "rail mass per unit length", r"\rho A", (5.0, 300.0), display=(1.0, "kg/m")))
    shear_coefficient: float = field(default=0.34, metadata=field_info(
        "1", "Timoshenko shear coefficient", r"\kappa", (0.01, 1.0)))
    youngs_modulus: float = field(default=210e9, metadata=field_info(
        "Pa", "Young's modulus of rail steel", "E", (1e10, 1e12), display=_GPA))
    poisson_ratio: float = field(default=STEEL_POISSON_RATIO, metadata=field_info(
        "1", "Poisson's ratio of rail steel", r"\nu", (0.0, 0.5), zero_allowed=True))
    shear_modulus: float | None = field(default=None, metadata=field_info(
        "Pa", "shear modulus of rail steel", "G", (1e9, 1e12), display=_GPA))
    density: float = field(default=7850.0, metadata=field_info(
        "kg m-3", "density of rail steel", r"\rho", (1e3, 2e4), display=(1.0, "kg/m³")))
    sleeper_mass: float = field(default=142.5, metadata=field_info(
        "kg", "sleeper mass per rail (half a sleeper)", r"M_\mathrm{s}", (10.0, 2000.0), levels=(50.0, 142.5, 202.0)))
    sleeper_spacing: float = field(default=0.6, metadata=field_info(
        "m", "sleeper spacing", r"l_\mathrm{s}", (0.2, 2.0), levels=(0.5, 0.6, 0.7)))
    pad_stiffness: float = field(default=1000e6, metadata=field_info(
        "N m-1", "railpad stiffness", r"k_\mathrm{p}", (1e6, 1e10), display=_MN,
        levels=(30e6, 1000e6, 1000e6)))
    pad_damping: float = field(default=30e3, metadata=field_info(
        "N s m-1", "railpad damping", r"c_\mathrm{p}", (1e2, 1e7), zero_allowed=True, display=_KNS,
        levels=(20e3, 30e3, 1970e3)))
    ballast_stiffness: float = field(default=50e6, metadata=field_info(
        "N m-1", "ballast/subgrade stiffness per sleeper and rail", r"k_\mathrm{b}", (1e6, 1e10), display=_MN,
        levels=(30e6, 50e6, 200e6)))
    ballast_damping: float = field(default=55e3, metadata=field_info(
        "N s m-1", "ballast/subgrade damping per sleeper and rail", r"c_\mathrm{b}", (1e2, 1e7), zero_allowed=True,
        display=_KNS))
    name: str = field(default="nominal", compare=False)

    def __post_init__(self):
        _validate(self)
        if self.shear_modulus is None:
            object.__setattr__(self, "shear_modulus", self.youngs_modulus / (2 * (1 + self.poisson_ratio)))
            check_parameter("shear_modulus", self.shear_modulus)
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a str label; got {type(self.name).__name__} {self.name!r}")

    @property
    def area(self) -> float:
        """Rail cross-section area A = rho*A / rho [m2]."""
        return self.mass_per_length / self.density

    @property
    def second_moment(self) -> float:
        """Rail second moment of area I = EI / E [m4]."""
        return self.bending_stiffness / self.youngs_modulus

    @property
    def shear_stiffness(self) -> float:
        """Timoshenko shear stiffness kappa*A*G [N]."""
        return self.shear_coefficient * self.area * self.shear_modulus

    @property
    def rotary_inertia(self) -> float:
        """Rotary inertia per length rho*I [kg m]."""
        return self.density * self.second_moment

    @property
    def support_static_stiffness(self) -> float:
        """Pad and ballast in series, k_p k_b / (k_p + k_b) [N m-1] (eq 49)."""
        kp, kb = self.pad_stiffness, self.ballast_stiffness
        return kp * kb / (kp + kb)


def hertz_stiffness(wheel_load: float) -> float:
    """Linearised Hertz contact stiffness k_H = (3e22 Q)^(1/3).

    Paper, Section 3 (ref. [37] there); the extraction prints the cube root over
    the constant only, which is dimensionally wrong (see the book's notes).

    Parameters
    ----------
    wheel_load : float
        Static wheel load Q [N].

    Returns
    -------
    float
        Contact stiffness k_H [N m-1].

    References
    ----------
    Sadri & Steenbergen (2018), Section 3. https://doi.org/10.1016/j.jsv.2018.01.029
    """
    return (3e22 * check_parameter("wheel_load", wheel_load)) ** (1.0 / 3.0)


@dataclass(frozen=True)
class Wheel:
    """The moving unsprung wheel mass and its contact spring.

    Parameters
    ----------
    wheel_mass : float
        Unsprung mass per wheel m_w [kg].
    wheel_load : float
        Static wheel load Q (half the axle load) [N].
    contact_stiffness : float or None
        Linearised Hertz stiffness k_H [N m-1]; ``None`` derives it from the
        wheel load with :func:`hertz_stiffness`.

    References
    ----------
    Sadri & Steenbergen (2018), Section 3 and Table 1.
    https://doi.org/10.1016/j.jsv.2018.01.029
    """

    wheel_mass: float = field(default=900.0, metadata=field_info(
        "kg", "unsprung wheel mass", r"m_\mathrm{w}", (50.0, 1e4), levels=(600.0, 900.0, 1200.0)))
    wheel_load: float = field(default=100e3, metadata=field_info(
        "N", "static wheel load (half the axle load)", "Q", (1e3, 1e6), display=(1e-3, "kN")))
    contact_stiffness: float | None = field(default=None, metadata=field_info(
        "N m-1", "linearised Hertz contact stiffness", r"k_\mathrm{H}", (1e7, 1e11), display=_MN))

    def __post_init__(self):
        _validate(self)
        if self.contact_stiffness is None:
            object.__setattr__(self, "contact_stiffness", hertz_stiffness(self.wheel_load))


def _collect() -> dict[str, ParameterInfo]:
    out = {}
    for cls in (Track, Wheel):
        for f in dataclasses.fields(cls):
            if "info" in f.metadata:
                out[f.name] = dataclasses.replace(f.metadata["info"], name=f.name)
    return out


PARAMETERS: Mapping[str, ParameterInfo] = types.MappingProxyType(_collect())
"""Every :class:`Track` and :class:`Wheel` parameter name -> its :class:`ParameterInfo`."""

UNITS: Mapping[str, str] = types.MappingProxyType({n: p.units for n, p in PARAMETERS.items()})
"""SI unit (UDUNITS grammar) of every parameter name of :class:`Track` and :class:`Wheel`."""

TABLE1: Mapping[str, tuple[float, float, float]] = types.MappingProxyType(
    {n: p.levels for n, p in PARAMETERS.items() if p.levels is not None})
"""Table 1 (reconstructed): parameter -> (lower, nominal, upper), SI units.
The rail profile varies from "54E1 (paper)" (nominal) to "60E1 (paper)"."""

TRACK_PARAMETERS = tuple(f.name for f in dataclasses.fields(Track) if f.name in PARAMETERS)
WHEEL_PARAMETERS = tuple(f.name for f in dataclasses.fields(Wheel))


def parameter_info(name: str) -> ParameterInfo:
    """The :class:`ParameterInfo` of parameter ``name``; ValueError lists the valid names.

    Parameters
    ----------
    name : str
        A :class:`Track` or :class:`Wheel` field name.

    Returns
    -------
    ParameterInfo
        Its unit, long name, symbol, Table 1 levels, display scale and plausible range.
    """
    try:
        return PARAMETERS[name]
    except KeyError:
        raise ValueError(f"unknown parameter {name!r}; valid: {sorted(PARAMETERS)}") from None


NOMINAL_TRACK = Track()
"""The paper's nominal track (Table 1 as reconstructed in the book's notes)."""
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


def rail_profile(name: str, track: Track = NOMINAL_TRACK) -> Track:
    """Return ``track`` with the rail of profile ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`RAIL_PROFILES` (``"60E1 (paper)"``).
    track : Track
        The track whose rail is replaced (EI [N m2] and rho*A [kg m-1]).

    Returns
    -------
    Track
        Named ``name``.

    References
    ----------
    Sadri & Steenbergen (2018), Table 1 (the "paper" profiles);
    EN 13674-1 (the section values). https://doi.org/10.1016/j.jsv.2018.01.029
    """
    if name not in RAIL_PROFILES:
        raise ValueError(f"unknown rail profile {name!r}; valid: {sorted(RAIL_PROFILES)}")
    return dataclasses.replace(track, name=name, **RAIL_PROFILES[name])


def with_parameters(track: Track, wheel: Wheel, **values) -> tuple[Track, Wheel]:
    """Return copies of ``track`` and ``wheel`` with named parameters replaced.

    Parameters
    ----------
    track : Track
        The track to start from.
    wheel : Wheel
        The wheel to start from.
    **values
        Parameter name (a key of :data:`PARAMETERS`) -> value in its SI unit
        (:data:`UNITS`); checked as by :func:`check_parameter`.

    Returns
    -------
    tuple of Track and Wheel
        The new track and wheel. A derived parameter (the shear modulus from
        E and nu, the contact stiffness from the wheel load) is derived again
        when what it depends on is replaced and it is not given itself.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the valid ones) or a bad value.
    """
    unknown = set(values) - set(PARAMETERS)
    if unknown:
        raise ValueError(f"unknown parameter name(s) {sorted(unknown)}; valid: {sorted(PARAMETERS)}")
    for derived, sources in _DERIVED.items():
        if derived not in values and any(s in values for s in sources):
            values[derived] = None
    t = {k: v for k, v in values.items() if k in TRACK_PARAMETERS}
    w = {k: v for k, v in values.items() if k in WHEEL_PARAMETERS}
    return (dataclasses.replace(track, **t) if t else track), (dataclasses.replace(wheel, **w) if w else wheel)


def track_and_wheel(namespace: dict, track: Track = NOMINAL_TRACK,
                    wheel: Wheel = NOMINAL_WHEEL) -> tuple[Track, Wheel]:
    """Track and wheel from the parameter names found in ``namespace``.

    Every key of ``namespace`` that is a :class:`Track` or :class:`Wheel` field
    replaces the value of ``track``/``wheel``; other keys are ignored. This is how
    a chapter's ``parameters`` cell (one variable per physical parameter, SI
    units) becomes validated objects: ``track, wheel = track_and_wheel(globals())``.

    Parameters
    ----------
    namespace : dict
        Names -> values; the values of parameter names are in their SI unit (:data:`UNITS`).
    track, wheel : Track, Wheel
        The track and wheel to start from (default nominal).

    Returns
    -------
    tuple of Track and Wheel
        As :func:`with_parameters` gives them.
    """
    return with_parameters(track, wheel, **{k: v for k, v in namespace.items() if k in PARAMETERS})


def parameters_dict(track: Track, wheel: Wheel) -> dict[str, float]:
    """All parameters of ``track`` and ``wheel`` as a flat dict (SI units, derived ones resolved).

    Parameters
    ----------
    track : Track
    wheel : Wheel

    Returns
    -------
    dict
        Parameter name -> value [its unit, :data:`UNITS`], track fields first.
    """
    return {n: getattr(track, n) for n in TRACK_PARAMETERS} | {n: getattr(wheel, n) for n in WHEEL_PARAMETERS}
