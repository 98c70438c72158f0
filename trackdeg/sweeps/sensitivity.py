"""Global (variance-based) sensitivity of the design: Sobol indices with SALib.

The Sobol indices of an output Y = f(X_1, ..., X_k) of independent random
factors split its variance: the first-order index S_i = V[E(Y|X_i)] / V(Y) is
the share explained by X_i alone, the total index S_Ti = E[V(Y|X_~i)] / V(Y)
the share in which X_i takes part, alone or through interactions; S_Ti - S_i
is what a one-at-a-time study cannot see. They are estimated from a Saltelli
sample (Sobol' sequence, N base points, N (2k + 2) model runs with second-order
indices, N (k + 2) without) with SALib, and bootstrap confidence intervals.

Every factor is sampled on the unit interval u in [0, 1] and mapped to its
physical value by :class:`Factor` (uniform or log-uniform between its bounds;
the rail profile is one factor that moves bending stiffness and mass per
length together between two profiles). The same code path,
:func:`sobol`, serves the track design (:func:`design_sobol`, the model being
the sweep engine, :func:`trackdeg.sweep`) and test functions with known indices
(:func:`ishigami`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np
import xarray as xr

from ..moving import DEFAULT_NUMERICS, Numerics
from ..parameters import NOMINAL_TRACK, NOMINAL_WHEEL, RAIL_PROFILES, TABLE1, UNITS, Track, Wheel
from .engine import sweep
from .labels import LONG_NAMES

__all__ = ["Factor", "design_factors", "factor_cases", "sobol_sample", "sobol_indices", "sobol",
           "design_sobol", "ishigami", "ISHIGAMI_FACTORS", "ishigami_indices", "RAIL_FACTOR",
           "LOG_UNIFORM"]

RAIL_FACTOR = "rail_profile"
"""Name of the factor that interpolates the rail between two profiles."""
LOG_UNIFORM = ("pad_stiffness", "pad_damping")
"""Factors sampled log-uniformly by default: their Table 1 ranges span 1.5 and 2 decades."""


@dataclasses.dataclass(frozen=True)
class Factor:
    """An uncertain (design) factor and its distribution.

    Parameters
    ----------
    name : str
        A :class:`trackdeg.Track`/:class:`trackdeg.Wheel` parameter, or
        ``"rail_profile"`` (see ``profiles``), or any name for a test function.
    lower, upper : float
        Bounds, SI units (for the rail profile 0 and 1).
    scale : {"uniform", "log-uniform"}
        Uniform in the value, or in its logarithm (equal probability per decade).
    profiles : tuple of str, optional
        For the rail factor: the profiles (keys of :data:`trackdeg.RAIL_PROFILES`)
        at u = 0 and u = 1; bending stiffness and mass per length are
        interpolated linearly between them.
    units, long_name : str
        Labels (default from the parameter).
    """

    name: str
    lower: float
    upper: float
    scale: str = "uniform"
    profiles: tuple | None = None
    units: str = ""
    long_name: str = ""

    def __post_init__(self):
        if self.scale not in ("uniform", "log-uniform"):
            raise ValueError(f"scale of {self.name} must be 'uniform' or 'log-uniform'; got {self.scale!r}")
        if not (math.isfinite(self.lower) and math.isfinite(self.upper) and self.lower < self.upper):
            raise ValueError(f"bounds of {self.name} must be finite with lower < upper; "
                             f"got {self.lower!r}, {self.upper!r}")
        if self.scale == "log-uniform" and self.lower <= 0:
            raise ValueError(f"log-uniform {self.name} needs lower > 0; got {self.lower!r}")
        if self.profiles is not None:
            unknown = [p for p in self.profiles if p not in RAIL_PROFILES]
            if len(self.profiles) != 2 or unknown:
                raise ValueError(f"profiles must be two keys of RAIL_PROFILES; got {self.profiles!r}")
        if not self.units:
            object.__setattr__(self, "units", UNITS.get(self.name, "1"))
        if not self.long_name:
            default = (f"rail profile: 0 = {self.profiles[0]}, 1 = {self.profiles[1]}"
                       if self.profiles else LONG_NAMES.get(self.name, self.name))
            object.__setattr__(self, "long_name", default)

    def value(self, u):
        """Physical value(s) at unit-interval coordinate(s) ``u``."""
        u = np.asarray(u, float)
        if self.scale == "log-uniform":
            return self.lower * (self.upper / self.lower) ** u
        return self.lower + (self.upper - self.lower) * u


def design_factors(table: dict | None = None, *, log_uniform: Sequence[str] = LOG_UNIFORM,
                   rail: tuple | None = ("54E1 (paper)", "60E1 (paper)")) -> tuple[Factor, ...]:
    """The Table 1 design parameters as Sobol factors over their lower-upper ranges.

    Parameters
    ----------
    table : dict, optional
        parameter -> (lower, nominal, upper), SI (default :data:`trackdeg.TABLE1`).
    log_uniform : sequence of str
        Parameters sampled log-uniformly (default pad stiffness and pad damping).
    rail : tuple of two profile names or None
        The rail factor ``"rail_profile"``: EI and rho A interpolated together
        between the two profiles (a real rail is heavier when it is stiffer, so
        they are one factor, not two independent ones). ``None`` leaves it out.
    """
    table = TABLE1 if table is None else table
    factors = [] if rail is None else [Factor(RAIL_FACTOR, 0.0, 1.0, profiles=tuple(rail))]
    unknown = set(log_uniform) - set(table)
    if unknown:
        raise ValueError(f"log_uniform names {sorted(unknown)} are not factors; valid: {sorted(table)}")
    for name, (lower, _, upper) in table.items():
        factors.append(Factor(name, float(lower), float(upper),
                              "log-uniform" if name in log_uniform else "uniform"))
    return tuple(factors)


def factor_cases(factors: Sequence[Factor], u: np.ndarray) -> dict:
    """Columns of physical parameter values (SI) for unit-cube points ``u`` (rows).

    The rail factor becomes the two columns ``bending_stiffness`` and ``mass_per_length``.
    """
    u = np.atleast_2d(np.asarray(u, float))
    if u.shape[1] != len(factors):
        raise ValueError(f"u has {u.shape[1]} columns for {len(factors)} factors")
    out = {}
    for j, f in enumerate(factors):
        if f.profiles is not None:
            a, b = (RAIL_PROFILES[p] for p in f.profiles)
            s = f.value(u[:, j])
            for key in ("bending_stiffness", "mass_per_length"):
                out[key] = a[key] + (b[key] - a[key]) * s
        else:
            out[f.name] = f.value(u[:, j])
    return out


def _problem(factors):
    return {"num_vars": len(factors), "names": [f.name for f in factors], "bounds": [[0.0, 1.0]] * len(factors)}


def sobol_sample(factors: Sequence[Factor], n: int, *, second_order: bool = True, seed: int = 0) -> np.ndarray:
    """Saltelli sample on the unit cube: N (2k + 2) rows (N (k + 2) without second order).

    ``n`` (N, the number of base points) must be a power of 2. The sample of N
    is the first half of the sample of 2N with the same seed, so doubling N
    reuses every run.
    """
    from SALib.sample import sobol as salib_sobol

    if n < 2 or n & (n - 1):
        raise ValueError(f"n = {n!r} must be a power of 2 >= 2 (Sobol' sequence)")
    return salib_sobol.sample(_problem(factors), int(n), calc_second_order=second_order, seed=seed)


def _outputs(y, dim):
    """Model outputs as a DataArray along ``dim`` (an array's further axes named dim_0, dim_1, ...)."""
    if isinstance(y, xr.DataArray):
        return y
    return xr.DataArray(np.asarray(y, float), dims=[dim] + [f"dim_{i}" for i in range(np.ndim(y) - 1)])


def _rows_per_point(k, second_order):
    return 2 * k + 2 if second_order else k + 2


def sobol_indices(y, factors: Sequence[Factor], *, n: int | None = None, second_order: bool = True,
                  dim: str = "case", num_resamples: int = 1000, conf_level: float = 0.95,
                  seed: int = 0) -> xr.Dataset:
    """First-order, total (and second-order) Sobol indices with bootstrap confidence intervals.

    Parameters
    ----------
    y : array-like or xarray.DataArray
        Model outputs on a :func:`sobol_sample`, along ``dim`` (a DataArray may
        have further dimensions, e.g. speed: indices are computed for each).
    factors : sequence of Factor
    n : int, optional
        Use only the first ``n`` base points (default all): the indices of the
        sample of size ``n`` nested in a larger one.
    second_order : bool
        Whether the sample has the second-order blocks.
    num_resamples, conf_level, seed
        Bootstrap resamples, confidence level and the seed of the bootstrap
        (SALib takes a seed of 0 for "no seed" and draws afresh on every call,
        so ``seed + 1`` is passed on: the intervals are reproducible).

    Returns
    -------
    xarray.Dataset
        ``S1``, ``ST`` and their ``*_conf`` (half-width of the confidence
        interval, SALib's normal approximation of the bootstrap) over
        ``factor`` and the other dimensions of ``y``; ``S2``, ``S2_conf`` over
        (``factor``, ``factor_j``) when ``second_order``. Attribute
        ``base_samples`` = N and ``model_runs`` = N (2k + 2).
    """
    from SALib.analyze import sobol as salib_sobol

    k = len(factors)
    rows = _rows_per_point(k, second_order)
    y = _outputs(y, dim)
    total = y.sizes[dim]
    if total % rows:
        raise ValueError(f"{total} outputs along {dim!r} is not a multiple of {rows} = "
                         f"{'2k + 2' if second_order else 'k + 2'} (k = {k})")
    n_all = total // rows
    n = n_all if n is None else int(n)
    if not 2 <= n <= n_all:
        raise ValueError(f"n = {n} base points: must be in [2, {n_all}]")
    y = y.isel({dim: slice(0, n * rows)}).transpose(dim, ...)
    others = [d for d in y.dims if d != dim]
    flat = y.values.reshape(n * rows, -1)
    if not np.all(np.isfinite(flat)):
        raise ValueError("the outputs contain NaN or infinite values")
    keys = ["S1", "S1_conf", "ST", "ST_conf"] + (["S2", "S2_conf"] if second_order else [])
    res = {key: [] for key in keys}
    problem = _problem(factors)
    for j in range(flat.shape[1]):
        r = salib_sobol.analyze(problem, flat[:, j], calc_second_order=second_order,
                                num_resamples=num_resamples, conf_level=conf_level, seed=int(seed) + 1)
        for key in keys:
            res[key].append(np.asarray(r[key], float))
    shape = [y.sizes[d] for d in others]
    names = [f.name for f in factors]
    level = f"{conf_level:.0%}"
    labels = {"S1": "first-order Sobol index", "ST": "total Sobol index", "S2": "second-order Sobol index"}
    data = {}
    for key in keys:
        base = key.split("_")[0]
        arr = np.stack(res[key], axis=-1)                    # (factor[, factor_j], flat others)
        arr = arr.reshape(arr.shape[:-1] + tuple(shape))
        fdims = ["factor", "factor_j"] if base == "S2" else ["factor"]
        long_name = labels[base] + (f": half-width of the {level} bootstrap confidence interval"
                                    if key.endswith("_conf") else "")
        data[key] = (fdims + others, arr, {"units": "1", "long_name": long_name})
    coords = {"factor": ("factor", names, {"units": "1", "long_name": "Sobol factor"})}
    if second_order:
        coords["factor_j"] = ("factor_j", names, {"units": "1", "long_name": "second factor of a pair"})
    for d in others:
        if d in y.coords:
            coords[d] = y.coords[d].variable
            for c, var in y.coords.items():
                if c not in coords and var.dims == (d,):
                    coords[c] = var.variable
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(base_samples=n, model_runs=n * rows, second_order=int(second_order),
                    num_resamples=num_resamples, conf_level=conf_level, bootstrap_seed=seed,
                    estimator="SALib sobol.analyze (Saltelli 2010 first order, Jansen total)")
    return ds


def sobol(factors: Sequence[Factor], model: Callable[[dict], object], n: int, *,
          second_order: bool = True, seed: int = 0, nested: Sequence[int] = (),
          **analyze) -> tuple[xr.Dataset, object]:
    """Sample, evaluate ``model`` and estimate Sobol indices.

    ``model`` receives the physical columns of :func:`factor_cases` (a dict of
    equal-length arrays) and returns the outputs along the first axis (array or
    DataArray with dim ``case``). ``nested`` lists smaller N whose indices are
    also returned (from the first base points of the same sample), along a
    dimension ``base_samples``: this is how stability under doubling is shown
    (their second-order indices are NaN: only the whole sample's are estimated).
    Returns ``(indices, outputs)``.
    """
    u = sobol_sample(factors, n, second_order=second_order, seed=seed)
    y = model(factor_cases(factors, u))
    sizes = sorted(set(int(m) for m in nested) | {int(n)})
    full = sobol_indices(y, factors, n=sizes[-1], second_order=second_order, **analyze)
    if len(sizes) == 1:
        return full, y
    parts = [_nested_indices(y, factors, m, second_order, full, **analyze) for m in sizes[:-1]] + [full]
    ds = xr.concat(parts, dim="base_samples", combine_attrs="drop_conflicts")
    ds = ds.assign_coords(base_samples=("base_samples", sizes,
                                        {"units": "1", "long_name": "Sobol base sample size N"}))
    ds.attrs.update(base_samples=int(n), model_runs=int(u.shape[0]), second_order=int(second_order))
    return ds, y


def _nested_indices(y, factors, n, second_order, full, dim="case", **analyze):
    """First-order and total indices of the first ``n`` base points; S2 NaN (only the whole sample's are
    estimated). From the sample's first-order rows (A, AB_i, B: the BA_i rows serve S2 alone), which
    costs a quarter of an analysis with S2."""
    if not second_order:
        return sobol_indices(y, factors, n=n, second_order=False, dim=dim, **analyze)
    k = len(factors)
    rows = _rows_per_point(k, True)
    keep = (np.arange(n)[:, None] * rows + np.r_[np.arange(k + 1), rows - 1]).ravel()
    out = sobol_indices(_outputs(y, dim).isel({dim: keep}), factors, n=n, second_order=False, dim=dim, **analyze)
    return out.assign({key: full[key] * np.nan for key in ("S2", "S2_conf")})


def design_sobol(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, *, speed_kmh=(80.0, 140.0, 250.0),
                 n: int = 256, factors: Sequence[Factor] | None = None, second_order: bool = True,
                 seed: int = 0, nested: Sequence[int] = (), output: str = "energy_per_unit_damping",
                 beam: str = "timoshenko", numerics: Numerics = DEFAULT_NUMERICS, client=None,
                 n_workers=None, store=None, progress=None, **analyze) -> xr.Dataset:
    """Sobol indices of a track output with respect to the design factors, at several speeds.

    The sample (``n`` base points, :func:`design_factors` by default) is
    crossed with the speeds and run with the sweep engine, :func:`trackdeg.sweep`
    (parallel, resumable with ``store``). Returns the indices (dims
    ``factor``[, ``factor_j``], ``speed_kmh``[, ``base_samples``]) merged with
    the model runs: the variable ``output`` over (``case``, ``speed_kmh``) with
    the sampled parameters and the unit-cube coordinates ``u_<factor>`` as
    coordinates along ``case``.
    """
    factors = design_factors() if factors is None else tuple(factors)
    runs = {}

    def model(cases):
        ds = sweep(track, wheel, cases=cases, speed_kmh=list(np.atleast_1d(speed_kmh)), outputs=(output,),
                   beam=beam, numerics=numerics, client=client, n_workers=n_workers, store=store,
                   progress=progress)
        runs["ds"] = ds
        return ds[output]

    indices, _ = sobol(factors, model, n, second_order=second_order, seed=seed, nested=nested, **analyze)
    ds = runs["ds"]
    u = sobol_sample(factors, n, second_order=second_order, seed=seed)
    ucoords = {f"u_{f.name}": ("case", u[:, j], {"units": "1", "long_name": f"unit-cube coordinate of {f.name} "
                                                 f"({f.scale} between {f.lower:g} and {f.upper:g} {f.units})"})
               for j, f in enumerate(factors)}
    runs_ds = ds[[output, "error_estimate"]].assign_coords(ucoords)
    fvars = {f"bounds_{f.name}": ("bound", [f.lower, f.upper],
                                  {"units": f.units, "long_name": f"sampled range of {f.long_name or f.name}"})
             for f in factors}
    fvars["factor_scale"] = ("factor", [f.scale for f in factors], {"units": "1", "long_name": "sampling scale"})
    fvars["factor_units"] = ("factor", [f.units for f in factors], {"units": "1", "long_name": "units of the factor"})
    out = xr.merge([indices, runs_ds], combine_attrs="override").assign(fvars)
    out = out.assign_coords(bound=("bound", ["lower", "upper"], {"units": "1", "long_name": "end of the range"}))
    out.attrs = {**ds.attrs, **indices.attrs, "output": output}
    out.attrs.pop("sweep_signature", None)
    return out


# ------------------------------------------------------------------- test function
ISHIGAMI_FACTORS = tuple(Factor(f"x{i}", -math.pi, math.pi, units="1", long_name=f"Ishigami input x{i}")
                         for i in (1, 2, 3))
"""The three inputs of the Ishigami function, uniform on [-pi, pi]."""


def ishigami(cases: dict, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    """Ishigami function sin x1 + a sin^2 x2 + b x3^4 sin x1 of columns ``x1, x2, x3``."""
    x1, x2, x3 = (np.asarray(cases[k], float) for k in ("x1", "x2", "x3"))
    return np.sin(x1) + a * np.sin(x2) ** 2 + b * x3**4 * np.sin(x1)


def ishigami_indices(a: float = 7.0, b: float = 0.1) -> dict:
    """Analytic Sobol indices of :func:`ishigami`: {"S1": [...], "ST": [...], "S13": value}."""
    pi = math.pi
    v1 = 0.5 * (1 + b * pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = b**2 * pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return {"S1": np.array([v1, v2, 0.0]) / v, "ST": np.array([v1 + v13, v2, v13]) / v, "S13": v13 / v}
