"""The sweeps layer: many cases of the model, one engine.

- :mod:`~trackdeg.sweeps.cases`: one case and one chunk of cases (what a worker runs);
- :mod:`~trackdeg.sweeps.plan`: the validated cases of a sweep and its labelled result;
- :mod:`~trackdeg.sweeps.labels`: units, long names and the speed coordinates;
- :mod:`~trackdeg.sweeps.store`: the chunked, resumable store on disk;
- :mod:`~trackdeg.sweeps.executors`: in-process and Dask executors of the same chunks;
- :mod:`~trackdeg.sweeps.engine`: :func:`sweep`, which ties them together;
- :mod:`~trackdeg.sweeps.parametric`: speed sweeps and the one-at-a-time study on that engine;
- :mod:`~trackdeg.sweeps.sensitivity`: Sobol indices of the design, the model being :func:`sweep`.
"""

from .cases import STIFFNESS_OUTPUTS, SWEEP_OUTPUTS, VARIABLES, evaluate
from .engine import default_chunk_size, sweep
from .executors import worker_environment
from .labels import LONG_NAMES
from .parametric import LEVELS, design_variants, level_values, one_at_a_time, parameter_grid, speed_sweep
from .sensitivity import Factor, design_factors, design_sobol, factor_cases, sobol, sobol_indices, sobol_sample
from .store import StoreWarning, parts_directory

OUTPUTS = VARIABLES
"""Quantities a sweep can return: name -> (units, long_name); ``error_estimate`` is always returned."""

__all__ = ["sweep", "speed_sweep", "one_at_a_time", "level_values", "parameter_grid", "design_variants", "evaluate",
           "LEVELS",
           "VARIABLES", "OUTPUTS", "SWEEP_OUTPUTS", "STIFFNESS_OUTPUTS", "LONG_NAMES", "Factor",
           "design_factors", "design_sobol", "factor_cases", "sobol", "sobol_indices", "sobol_sample",
           "default_chunk_size", "parts_directory", "worker_environment", "StoreWarning"]
