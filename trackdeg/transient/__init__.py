"""Time-domain model of the same track: a finite rail on discrete supports.

The frequency-domain solver (:func:`trackdeg.solve`) needs a linear, uniform,
periodic track. This subpackage integrates the wheel running over a finite
finite-element rail in time, so that it can take what the frequency domain
cannot: the non-linear Hertz contact with loss of contact, a rail
irregularity, and supports that vary along the track. On the linear uniform
track it re-verifies the frequency-domain results independently.
"""

from .irregularity import HarmonicIrregularity, RandomIrregularity, fra_psd
from .model import (
    CONTACT_PATHS,
    BallastTransition,
    HangingSleeper,
    Mesh,
    build_mesh,
    clamped_flexibility,
    clamped_load_deflection,
    contact_kernel,
    element_matrices,
    shape_functions,
)
from .solver import (
    CI_TRANSIENT,
    CONTACTS,
    DEFAULT_TRANSIENT,
    TransientNumerics,
    TransientSolution,
    check_transient,
    hertz_coefficient,
    solve_transient,
)
from .studies import (
    PAD_FD_NUMERICS,
    RAILFE_CSV,
    compare_domains,
    contact_laws,
    convergence,
    design_ranking,
    hanging_sleeper_profiles,
    irregularity_sweep,
    railfe_figures,
    railfe_limitations,
    random_irregularity_runs,
    transition_profiles,
)

__all__ = ["HangingSleeper", "PAD_FD_NUMERICS", "RAILFE_CSV", "compare_domains", "contact_laws", "convergence",
           "design_ranking", "hanging_sleeper_profiles", "random_irregularity_runs",
           "irregularity_sweep", "railfe_figures", "railfe_limitations", "transition_profiles",
           "HarmonicIrregularity", "RandomIrregularity", "fra_psd", "BallastTransition", "Mesh",
           "build_mesh", "clamped_flexibility", "clamped_load_deflection", "contact_kernel", "CONTACT_PATHS",
           "element_matrices", "shape_functions", "CI_TRANSIENT", "CONTACTS", "DEFAULT_TRANSIENT",
           "TransientNumerics", "TransientSolution", "check_transient", "hertz_coefficient", "solve_transient"]
