"""The book's symbols: one table of symbol, meaning, display unit and where defined, the labels built
from it, and the glossary. The symbol, meaning (long name), display unit and scale of each track and
wheel parameter are those of its field (:data:`trackdeg.PARAMETERS`); only where the paper defines it
is written here.

:data:`SYMBOLS` serves Table 1, Table 2, the glossary and the figures' labels;
:data:`QUANTITIES` lists the derived quantities the glossary adds.
"""

from __future__ import annotations

from .. import parameters as pm
from ..parameter_info import plain_symbol
from .formats import table_value

__all__ = ["NOT_VARIED", "QUANTITIES", "SHORT_NAMES", "SYMBOLS", "case_label", "display", "glossary", "label",
           "short_label", "short_symbol"]

NOT_VARIED = "–"
"""Table 1's lower and upper cells of a parameter the study does not vary."""

_WHERE_DEFINED = {
    "bending_stiffness": "eq (3)",
    "mass_per_length": "eq (2)",
    "shear_coefficient": "eqs (2)–(3)",
    "youngs_modulus": r"Sec 3 ($G = E/2(1 + \nu)$)",
    "poisson_ratio": r"Sec 3 ($G = E/2(1 + \nu)$)",
    "shear_modulus": "eqs (2)–(3)",
    "density": r"eq (3) ($\rho I$)",
    "pad_stiffness": "eq (5)",
    "pad_damping": "eq (5)",
    "sleeper_mass": "eq (6)",
    "sleeper_spacing": "eq (7)",
    "ballast_stiffness": "eq (6)",
    "ballast_damping": "eq (6)",
    "wheel_mass": "eq (1)",
    "wheel_load": r"eq (1) ($m_\mathrm{tot}g$)",
    "contact_stiffness": "eq (4); Sec 3",
}
"""Where the paper defines each Track/Wheel field (the glossary's last column), in the glossary's order."""

_MEANING_ADDED = {
    # the page gives the formula the default follows; LaTeX, so not part of the NetCDF long_name
    "shear_modulus": r", $E/2(1 + \nu)$",
    "contact_stiffness": r", $\sqrt[3]{3\times10^{22}\,Q}$ ($Q$ in N)",
}
"""What the page's meaning of a parameter adds to its field's long name."""


def _parameter_row(name: str) -> tuple:
    """Symbol, meaning, display unit, display scale and where defined, from the field (ParameterInfo)."""
    info = pm.PARAMETERS[name]
    unit = "–" if info.units == "1" else info.display_units  # the book writes a dimensionless unit "–"
    return (f"${info.symbol}$", info.long_name + _MEANING_ADDED.get(name, ""), unit, info.display_scale,
            _WHERE_DEFINED[name])


SYMBOLS = {
    # name: (symbol, meaning, display unit, display scale (display = SI * scale), where defined)
    **{name: _parameter_row(name) for name in _WHERE_DEFINED},
    "speed": (r"$v$", "train speed", "km/h", 3.6, "eqs (1)–(2)"),
    "rail_profile": ("rail profile", "rail section (EI, ρA)", "", 1.0, "Table 1"),
}
"""Symbol, meaning, display unit, display scale and where defined, per parameter name."""

QUANTITIES = (
    # symbol, meaning, unit, where defined
    (r"$w_b(x, t)$", "rail deflection at $x$ and time $t$, downward positive", "m", "eqs (2)–(3)"),
    (r"$w_b(vt, t)$", "rail deflection under the moving wheel (the contact point)", "m", "eqs (4), (33)"),
    (r"$\psi_b(x, t)$", "rotation of the rail cross-section (Timoshenko)", "rad", "eqs (2)–(3)"),
    (r"$w_w(t)$", "wheel displacement, downward positive", "m", "eqs (1), (35)"),
    (r"$w_{s,0}(t)$", "displacement of sleeper 0", "m", "eqs (5)–(6)"),
    (r"$F_c(t)$", "wheel–rail contact force", "N", "eq (4)"),
    (r"$\omega$, $f$", "angular frequency, frequency", "rad/s, Hz", "Sec 2.1"),
    (r"$N_t$", "contact-force harmonics kept on each side ($2N_t + 1$ Fourier terms)", "–", "eq (9)"),
    (r"$\Omega$", r"sleeper-passing angular frequency $2\pi v/l_s$", "rad/s", "eq (9)"),
    (r"$\bar F_m$", r"Fourier coefficient of the contact force at $m\Omega$ ($\bar F_0 = Q$)", "N", "eq (9)"),
    (r"$k_m$", r"wavenumber of Floquet harmonic $m$, $2\pi m/l_s - \omega/v$", "rad/m", "eqs (12)–(13)"),
    (r"$\xi$", r"wavenumber $\omega/v$ of the moving frame; in the static solution the spatial Fourier variable",
     "rad/m", "eqs (31)–(35), (48)"),
    (r"$\bar W_m$", r"Floquet amplitude of the rail deflection's Fourier transform in harmonic $m$", "m s",
     "eqs (12)–(13)"),
    (r"$\Pi_m$", "rail rotation per deflection in harmonic $m$ (Timoshenko)", "rad/m", "eqs (16)–(17)"),
    (r"$\Lambda_m$", r"dynamic stiffness of the free rail per length in harmonic $m$ ($\Lambda^T_m$ Timoshenko, "
     r"$\Lambda^E_m$ Euler–Bernoulli)", "N/m²", "eqs (25)–(26)"),
    (r"$H_s(\omega)$", r"sleeper transfer $\hat w_{s,0}/\hat w_b(0, \omega)$", "–", "eq (19)"),
    (r"$G(\omega)$", "dynamic stiffness of one support (pad in series with sleeper on ballast)", "N/m",
     "eqs (19)–(22)"),
    (r"$\mathbf{CO}$", r"Floquet system matrix $\mathrm{diag}(\Lambda_m) + (G/l_s)\,\mathbf{1}\mathbf{1}^T$", "N/m²",
     "eqs (28)–(30)"),
    (r"$\Theta(\omega)$, $\theta(t)$", r"inverse of $\mathbf{CO}$ and its inverse Fourier transform; $\theta(0)/v$ "
     "is the flexibility under the wheel (m/N)", "m²/N", "eqs (30), (34)"),
    (r"$q$", r"rail deflection at the support, $\sum_n \bar W_n$ (Sherman–Morrison form of $\Theta$)", "m s",
     "model chapter, eq (30)"),
    (r"$n_e$", r"Brillouin zones kept beyond $N_t$ in the Floquet sum and the quadrature "
     "(`Numerics.extra_zones`)", "–", "model chapter"),
    (r"$G(x, x')$", "Green's function of the free infinite rail under a harmonic force", "m/N", "eqs (A.1)–(A.5)"),
    (r"$Z_s$", r"dynamic stiffness of a support in the receptance, $G(\omega)$", "N/m", "eq (A.7)"),
    (r"$Z_w$", r"dynamic stiffness of the wheel behind its contact spring, "
     r"$k_H m_w\omega^2/(k_H - m_w\omega^2)$", "N/m", "eq (A.8)"),
    (r"$E_{\mathrm{diss},0}$", "energy dissipated in the ballast under one sleeper per passage", "J", "eq (43)"),
    (r"$E_{\mathrm{diss},0}/c_\mathrm{b}$",
     "dissipation per unit ballast damping, the degradation indicator (the chapters' $E_b/c_b$)", "m²/s", "eq (43)"),
    (r"$f_1$", "first wheel/track resonance frequency", "Hz", "App A"),
    (r"$K$", r"static stiffness of one support, pad and ballast in series, $k_p k_b/(k_p + k_b)$", "MN/m", "eq (46)"),
    (r"$\Upsilon(x)$", "static Green's function of the free rail (bending and shear)", "m/N", "eq (50)"),
    (r"$k_{\mathrm{st}}$", r"static track stiffness $F_0/w_b(x_F)$ ($k_{\mathrm{st,min}}$: at midspan)", "MN/m",
     "eqs (49)–(52)"),
    (r"$\beta$", r"wavenumber of the smeared (Winkler) beam, $(k/4EI)^{1/4}$ with $k = K/l_s$", "1/m",
     "stiffness chapter"),
    (r"$k_{\mathrm{dyn},1}$", "dynamic stiffness $Q/w_b(vt, t)$", "MN/m", "eq (54)"),
    (r"$k_{\mathrm{dyn},2}$", "dynamic stiffness $F_c(t)/w_b(vt, t)$", "MN/m", "eq (55)"),
    (r"$\Delta k_{\mathrm{dyn},i}/k_{\mathrm{st,min}}$", r"variation of $k_{\mathrm{dyn},i}$ over a sleeper bay, "
     "per static stiffness at midspan", "%", "eq (56)"),
    (r"$\Delta_p$", "spread of $E_b/c_b$ over the Table 1 levels of parameter $p$", "m²/s", "Table 2"),
    (r"$S_i$, $S_{T,i}$", "first-order and total Sobol indices", "–", "sensitivity chapter"),
)
"""Derived quantities of the glossary: symbol, meaning, unit, where defined."""


def label(name: str, unit: bool = True) -> str:
    r"""Axis label of a parameter: "ballast/subgrade stiffness per sleeper and rail $k_\mathrm{b}$ (MN/m)"."""
    sym, meaning, disp, _, _ = SYMBOLS[name]
    text = f"{meaning.split(',')[0]} {sym}" if sym.startswith("$") else meaning
    return f"{text} ({disp})" if unit and disp not in ("", "–") else text


SHORT_NAMES = {"ballast_stiffness": "ballast stiffness", "ballast_damping": "ballast damping",
               "pad_stiffness": "pad stiffness", "pad_damping": "pad damping", "sleeper_mass": "sleeper mass",
               "sleeper_spacing": "sleeper spacing", "wheel_mass": "unsprung mass", "rail_profile": "rail profile"}
"""Short names of the design parameters for legends and tick labels."""


def short_label(name: str) -> str:
    r"""Legend label of a design parameter: "ballast stiffness $k_\mathrm{b}$", "rail profile"."""
    sym = SYMBOLS[name][0] if name in SYMBOLS else ""
    text = SHORT_NAMES.get(name, name.replace("_", " "))
    return f"{text} {sym}" if sym.startswith("$") else text


def display(name: str, value: float) -> float:
    """``value`` (SI) in the display unit of ``name``."""
    return float(value) * SYMBOLS[name][3]


def short_symbol(name: str) -> str:
    """Plain-text symbol of a parameter for table headers: "k_b", "ρ A", "rail profile"."""
    return plain_symbol(SYMBOLS[name][0] if name in SYMBOLS else name)


def case_label(parameter: str, level: str) -> str:
    r"""A one-at-a-time variant for a table row: "$k_\mathrm{b}$ lower", "rail profile upper"."""
    return f"{SYMBOLS[parameter][0] if parameter in SYMBOLS else parameter} {level}"


def glossary(track: pm.Track = pm.NOMINAL_TRACK, wheel: pm.Wheel = pm.NOMINAL_WHEEL):
    """Every symbol of the book: symbol, meaning, unit, nominal value, where defined.

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    values = pm.parameters_dict(track, wheel)
    values["poisson_ratio"] = track.youngs_modulus / (2 * track.shear_modulus) - 1
    rows = []
    for name, (sym, meaning, unit, _, where) in SYMBOLS.items():
        if name in ("rail_profile", "speed"):
            continue
        rows.append({"symbol": sym, "meaning": meaning, "unit": unit,
                     "nominal value": table_value(display(name, values[name])), "where defined": where})
    rows.append({"symbol": SYMBOLS["speed"][0], "meaning": "train speed", "unit": "km/h",
                 "nominal value": "0–300 (swept)", "where defined": SYMBOLS["speed"][4]})
    for sym, meaning, unit, where in QUANTITIES:
        rows.append({"symbol": sym, "meaning": meaning, "unit": unit, "nominal value": NOT_VARIED,
                     "where defined": where})
    return pd.DataFrame(rows)
