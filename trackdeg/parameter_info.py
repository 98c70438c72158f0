"""What is known about one parameter apart from its value, and the check of a value against it.

A :class:`ParameterInfo` holds a parameter's unit (UDUNITS grammar), long name,
symbol, Table 1 levels, display scale and plausible range; :meth:`ParameterInfo.check`
refuses a value outside that range with a message naming the parameter, its unit,
the valid range and the probable unit slip. The fields of :class:`trackdeg.Track`
and :class:`trackdeg.Wheel` carry one each (:func:`field_info`).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import numbers
import re
from collections.abc import Iterator
from dataclasses import dataclass

__all__ = ["ParameterInfo", "allow_implausible", "field_info"]


@dataclass(frozen=True)
class ParameterInfo:
    """What is known about one parameter, apart from its value.

    Parameters
    ----------
    name : str
        Field name (``pad_stiffness``).
    units : str
        SI unit in UDUNITS grammar (``"N m-1"``); the value is stored in it.
    long_name : str
        Descriptive name, for NetCDF ``long_name`` and tables.
    symbol : str
        The paper's symbol in LaTeX, without dollars (``r"k_\\mathrm{p}"``).
    plausible : tuple of float
        (lowest, highest) value accepted, in ``units``; outside it the value is
        refused as a probable unit slip (see :meth:`check`).
    zero_allowed : bool
        Whether exactly 0 is accepted below the plausible range (dampings).
    display_scale, display_units : float, str
        Display a value as ``value * display_scale`` in ``display_units``
        (``1e-6``, ``"MN/m"``).
    levels : tuple of float or None
        Table 1 of the paper (lower, nominal, upper) in ``units``, where the
        table gives all three.
    """

    name: str
    units: str
    long_name: str
    symbol: str
    plausible: tuple[float, float]
    zero_allowed: bool = False
    display_scale: float = 1.0
    display_units: str | None = None
    levels: tuple[float, float, float] | None = None

    @property
    def attrs(self) -> dict[str, str]:
        """NetCDF attributes ``units`` and ``long_name`` of a variable holding this parameter."""
        return {"units": self.units, "long_name": self.long_name}

    @property
    def plain_symbol(self) -> str:
        """The symbol as plain text, for NetCDF long names and table headers: ``"k_p"``, ``"ρ A"``."""
        return plain_symbol(self.symbol)

    def label(self) -> str:
        """Axis label: the symbol and the display unit, ``"$k_\\mathrm{p}$ (MN/m)"``."""
        return f"${self.symbol}$ ({self.display_units or self.units})"

    def display(self, value: float) -> float:
        """``value`` (in :attr:`units`) in :attr:`display_units`."""
        return value * self.display_scale

    def range_text(self) -> str:
        """The accepted values as text, in the SI unit and the display unit."""
        lo, hi = self.plausible
        text = f"{lo:g}–{hi:g} " + ("(dimensionless)" if self.units == "1" else self.units)
        if self.display_scale != 1:
            text += f" ({self.display(lo):g}–{self.display(hi):g} {self.display_units})"
        return ("0 or " if self.zero_allowed else "") + text

    def check(self, value: object, name: str | None = None) -> float:
        """``value`` as a float in :attr:`units`, or ValueError naming the parameter, its unit and range.

        The rules are those of :func:`trackdeg.check_parameter`; ``name`` (default
        :attr:`name`) is the name the message gives.
        """
        name = name or self.name
        if getattr(value, "ndim", None) == 0 and hasattr(value, "item"):  # 0-d array
            value = value.item()
        if type(value) is float and math.isfinite(value) and value > 0:  # the common case, no message built
            x = value
        else:
            x = _checked_number(name, value, self)
        lo, hi = self.plausible
        if not (x == 0 or lo <= x <= hi or _unchecked.get()):
            raise ValueError(f"{name} = {value!r} is implausible for a value in {self.units} (SI): "
                             f"plausible {self.range_text()}{_slip_hint(self, x)}")
        return x


_GREEK = {"rho": "ρ", "kappa": "κ", "nu": "ν", "psi": "ψ", "omega": "ω"}


def plain_symbol(latex: str) -> str:
    r"""A LaTeX symbol as plain text: ``$k_\mathrm{p}$`` -> ``k_p``, ``\rho A`` -> ``ρ A``."""
    text = re.sub(r"\\mathrm\{([^}]*)\}", r"\1", latex.strip("$"))
    text = re.sub(r"\\([a-zA-Z]+)", lambda m: _GREEK.get(m.group(1), m.group(1)), text)
    return text.replace("{", "").replace("}", "")


def field_info(units: str, long_name: str, symbol: str, plausible: tuple[float, float], *,
               zero_allowed: bool = False, display: tuple[float, str | None] = (1.0, None),
               levels: tuple[float, float, float] | None = None) -> dict:
    """Dataclass field metadata holding a :class:`ParameterInfo` (its name is filled in from the field's).

    ``display`` is (scale, unit) of :attr:`ParameterInfo.display_scale` and
    :attr:`ParameterInfo.display_units` (unit None: ``units``); the other
    arguments are the :class:`ParameterInfo` fields of the same names.
    """
    return {"info": ParameterInfo("", units, long_name, symbol, plausible, zero_allowed,
                                  display[0], display[1] or units, levels)}


_unchecked = contextvars.ContextVar("trackdeg_unchecked_ranges", default=False)


@contextlib.contextmanager
def allow_implausible() -> Iterator[None]:
    """Accept values outside the plausible ranges, for limit studies (e.g. G -> infinity).

    Inside the ``with`` block a :class:`Track`/:class:`Wheel` still refuses
    booleans, non-numbers, non-finite values and values <= 0 (< 0 where zero is
    allowed), but not implausible magnitudes.
    """
    token = _unchecked.set(True)
    try:
        yield
    finally:
        _unchecked.reset(token)


_SLIPS = {"m": (("cm", 1e-2), ("mm", 1e-3), ("km", 1e3)), "kg": (("t", 1e3), ("g", 1e-3)),
          "1": (("percent", 1e-2),)}
"""Unit slips worth suggesting, per unit; other units get the prefixes k, M and G."""


def _slip_hint(info: ParameterInfo, x: float) -> str:
    """"; did you give MN/m? ..." when ``x`` read in another unit would be plausible."""
    lo, hi = info.plausible
    candidates = [(info.display_units, 1 / info.display_scale)] if info.display_scale != 1 else []
    candidates += _SLIPS.get(info.units, tuple((p + info.units, f) for p, f in
                                               (("k", 1e3), ("M", 1e6), ("G", 1e9))))
    for unit, factor in candidates:
        if lo <= x * factor <= hi:
            return f"; did you give {unit}? {info.name} is in {info.units}"
    return ""


def _checked_number(name: str, value: object, info: ParameterInfo) -> float:
    """``value`` as a finite float >= 0 (> 0 unless zero is allowed), or ValueError (check_parameter)."""
    where = f"{name} (in {info.units}, valid {info.range_text()})"
    if isinstance(value, str):
        try:
            x = float(value.strip())
        except ValueError:
            raise ValueError(f"{name} must be a number; got the string {value!r}. {where}") from None
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, not {type(value).__name__} {value!r}. {where}")
    else:
        x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite; got {value!r}. {where}")
    if x < 0 or (x == 0 and not info.zero_allowed):
        bound = ">= 0" if info.zero_allowed else "> 0"
        raise ValueError(f"{name} = {value!r} {info.units} is out of range: it must be {bound} {info.units}. "
                         f"{where}")
    return x
