"""Tabulated, interpolated exact two-sphere resistance scalars (equal spheres, Kim & Karrila units).

Normalisation: A/6πa, B/4πa², C/8πa³, G/4πa², H/8πa³, M/(20/3)πa³ with viscosity 1, a = 1;
the argument is the centre separation s = r/a (contact s = 2, gap xi = s - 2).

Evaluation, by range of s:

* xi < xi_min (first grid point, 1e-6): near-contact forms h1/xi + h2 ln(1/xi) + A + h3 xi ln(1/xi)
  (`asymptotic.py`), error O(xi) < 1e-6 absolute.
* xi_min <= xi <= s_max - 2: cubic spline in x = ln xi of the *regular part*
  g = F - exp(-xi) (h1/xi + h2 ln(1/xi) + h3 xi ln(1/xi)); the singular terms are added back
  exactly, so combinations such as X^A_11 + X^A_12, whose 1/xi parts cancel, keep full accuracy.
* s > s_max (= 20): the convergent twin-multipole series sum_m a_m (2/s)^m itself, truncated at
  m = FAR_ORDER (truncation below double precision for s > 20).  No ValueError: the series
  converges there.
* s <= 2 (or NaN): ValueError, in the numpy and the numba path alike.

The table file is written by scripts/generate_resistance_table.py; it is read once (cached).
In njit hot loops prefer `interpolate_scalars_into` (no allocation, ~0.07 µs per call) over
`interpolate_scalars` (~0.13 µs, allocates the result); `benchmarks/bench_twosphere.py`.
"""

from __future__ import annotations

import functools
import json
from importlib import resources
from pathlib import Path

import numba
import numpy as np

from colloidkit_builtin.hydrodynamics.twosphere.asymptotic import SCALAR_NAMES

__all__ = [
    "SCALAR_NAMES",
    "FAR_ORDER",
    "TABLE_PATH",
    "load_table",
    "table_arrays",
    "table_metadata",
    "resistance_scalars",
    "interpolate_scalars",
    "interpolate_scalars_into",
]

FAR_ORDER = 30
TABLE_PATH = Path(str(resources.files("colloidkit_builtin") / "hydrodynamics" / "data"))
TABLE_FILE = TABLE_PATH / "twosphere_table.npz"


def window(xi: np.ndarray | float) -> np.ndarray | float:
    """Weight exp(-xi) on the singular terms that are subtracted before interpolation."""
    return np.exp(-xi)


def singular_terms(xi: np.ndarray, lub: np.ndarray) -> np.ndarray:
    """h1/xi + h2 ln(1/xi) + h3 xi ln(1/xi), shape (len(xi), 22)."""
    xi = np.asarray(xi, dtype=float)[:, None]
    lg = -np.log(xi)
    return lub[:, 0] / xi + lub[:, 1] * lg + lub[:, 2] * xi * lg


def spline_coefficients(xi: np.ndarray, values: np.ndarray, lub: np.ndarray) -> np.ndarray:
    """Cubic-spline coefficients (n-1, 4, 22), ascending powers of (ln xi - ln xi_i), of the
    regular part g = F - exp(-xi) * singular(xi) on a grid uniform in ln xi."""
    from scipy.interpolate import CubicSpline

    g = values - window(xi)[:, None] * singular_terms(xi, lub)
    spl = CubicSpline(np.log(xi), g, axis=0, bc_type="not-a-knot")
    return np.ascontiguousarray(np.transpose(spl.c[::-1], (1, 0, 2)))


@functools.cache
def load_table(path: str | None = None) -> dict[str, np.ndarray]:
    """Read the npz once and build the spline; returns plain arrays (see `table_arrays`)."""
    fname = Path(path) if path is not None else TABLE_FILE
    if not fname.exists():
        raise FileNotFoundError(
            f"{fname} missing; run scripts/generate_resistance_table.py to create it"
        )
    with np.load(fname, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    xi = data["xi"]
    x = np.log(xi)
    data["coef"] = spline_coefficients(xi, data["values"], data["lubrication"])
    data["x0"] = np.float64(x[0])
    data["inv_dx"] = np.float64((len(x) - 1) / (x[-1] - x[0]))
    data["x_last"] = np.float64(x[-1])
    return data


def table_metadata(path: str | None = None) -> dict:
    """The generator's metadata (orders, convergence and accuracy figures, version)."""
    return json.loads(str(load_table(path)["metadata"]))


def table_arrays(
    path: str | None = None,
) -> tuple[float, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Plain float64 arrays for `interpolate_scalars`:

    (x0, inv_dx, coef (n-1, 4, 22), lubrication transposed (3, 22), contact constants (22,),
     far-field t-coefficients (22, FAR_ORDER+1), s_max).
    """
    d = load_table(path)
    return (
        float(d["x0"]),
        float(d["inv_dx"]),
        d["coef"],
        np.ascontiguousarray(d["lubrication"].T),
        np.ascontiguousarray(d["contact"]),
        np.ascontiguousarray(d["a"][:, : FAR_ORDER + 1]),
        float(d["s"][-1]),
    )


@numba.njit(cache=True, error_model="numpy")
def interpolate_scalars(
    s: float,
    x0: float,
    inv_dx: float,
    coef: np.ndarray,
    lub: np.ndarray,
    contact: np.ndarray,
    afar: np.ndarray,
    s_max: float,
) -> np.ndarray:
    """All 22 scalars (K&K normalisation) at separation s = r/a; njit, callable from njit code.

    Arguments after s are `table_arrays()` in order.  Raises ValueError for s <= 2.
    """
    out = np.empty(22)
    interpolate_scalars_into(s, out, x0, inv_dx, coef, lub, contact, afar, s_max)
    return out


@numba.njit(cache=True, error_model="numpy", fastmath=True)
def interpolate_scalars_into(
    s: float,
    out: np.ndarray,
    x0: float,
    inv_dx: float,
    coef: np.ndarray,
    lub: np.ndarray,
    contact: np.ndarray,
    afar: np.ndarray,
    s_max: float,
) -> None:
    """Allocation-free `interpolate_scalars`: writes the 22 scalars into out (shape (22,))."""
    xi = s - 2.0
    if not xi > 0.0:
        raise ValueError("interpolate_scalars: spheres overlap or touch (s <= 2)")
    if s > s_max:
        t = 2.0 / s
        nf = afar.shape[1]
        for j in range(22):
            acc = 0.0
            for m in range(nf - 1, -1, -1):
                acc = acc * t + afar[j, m]
            out[j] = acc
        return
    x = np.log(xi)
    lg = -x
    if x < x0:
        for j in range(22):
            out[j] = lub[0, j] / xi + lub[1, j] * lg + contact[j] + lub[2, j] * xi * lg
        return
    u = (x - x0) * inv_dx
    i = int(u)
    nint = coef.shape[0]
    if i >= nint:
        i = nint - 1
    d = (u - i) / inv_dx
    w = np.exp(-xi)
    inv_xi = 1.0 / xi
    xlg = xi * lg
    for j in range(22):
        g = coef[i, 0, j] + d * (coef[i, 1, j] + d * (coef[i, 2, j] + d * coef[i, 3, j]))
        out[j] = g + w * (lub[0, j] * inv_xi + lub[1, j] * lg + lub[2, j] * xlg)


def resistance_scalars(s: np.ndarray | float, path: str | None = None) -> np.ndarray:
    """The 22 scalars at separations s (r/a), shape (len(s), 22), columns in SCALAR_NAMES order.

    Raises ValueError if any s <= 2 (overlap/contact).
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    if np.any(~(s > 2.0)):
        raise ValueError("resistance_scalars: spheres overlap or touch (s <= 2)")
    return _interpolate_many(s, *table_arrays(path))


@numba.njit(cache=True)
def _interpolate_many(
    s: np.ndarray,
    x0: float,
    inv_dx: float,
    coef: np.ndarray,
    lub: np.ndarray,
    contact: np.ndarray,
    afar: np.ndarray,
    s_max: float,
) -> np.ndarray:
    out = np.empty((s.shape[0], 22))
    for k in range(s.shape[0]):
        interpolate_scalars_into(s[k], out[k], x0, inv_dx, coef, lub, contact, afar, s_max)
    return out
