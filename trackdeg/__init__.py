"""trackdeg: energy dissipation in railway track under a moving wheel.

A frequency-domain model of an infinite rail (Euler-Bernoulli or Timoshenko)
on discrete periodic supports (railpad, rigid sleeper, ballast) loaded by a
moving unsprung wheel mass, after Sadri & Steenbergen (2018), J. Sound Vib.
419, 281-301. SI units throughout.
"""

from .accuracy import ConvergenceLog, check_outputs, output_errors, record_convergence, waveform_outputs
from .energy import (
    EnergyBalance,
    ballast_dissipation,
    energy_balance,
    energy_per_unit_damping,
    load_work,
    pad_dissipation,
)
from .grids import stepped_values
from .moving import DEFAULT_NUMERICS, ConvergenceWarning, Numerics, Solution, check_speed, solve
from .parameters import (
    NOMINAL_TRACK,
    NOMINAL_WHEEL,
    PARAMETERS,
    RAIL_PROFILES,
    TABLE1,
    UNITS,
    ParameterInfo,
    Track,
    Wheel,
    allow_implausible,
    check_parameter,
    hertz_stiffness,
    parameter_info,
    parameters_dict,
    rail_profile,
    track_and_wheel,
    with_parameters,
)
from .provenance import _installed_version, version_info
from .rail import beam_operator, critical_speed, greens_function
from .receptance import first_resonance, pinned_pinned_closed_form, pinned_pinned_frequency, receptance
from .stiffness import dynamic_stiffness, dynamic_stiffness_variation, static_deflection, static_stiffness
from .supports import sleeper_transfer, support_stiffness
from .sweeps import (
    LEVELS,
    design_factors,
    design_sobol,
    design_variants,
    evaluate,
    level_values,
    one_at_a_time,
    parameter_grid,
    sobol,
    sobol_indices,
    speed_sweep,
    sweep,
)
from .transient import BallastTransition, HarmonicIrregularity, RandomIrregularity, TransientNumerics, solve_transient

__version__ = _installed_version()
"""The installed version (setuptools-scm); :func:`version_info` gives the running code's,
with commit and dirty state."""
