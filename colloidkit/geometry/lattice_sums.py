"""Lattice sums of a pair energy: the driver that lifts any jitted pair function (eqs. 3, 6, 18).

A pair energy u(r) (units 3 eps psi^2 / a^2 per volume fraction, r the centre distance in units
of the radius a, contact at r = 2) is lifted to sums over every lattice point y = X n,
n in Z^3 \\ {0}, with |y| < r_cut:

    V        = phi sum u(r)                                      (eq. 3, no factor 1/2)
    n<xF>    = phi sum (-u'(r)/r) y y^T                          (eq. 6, 3x3, = -dV/dE)
    G0       = phi sum [(u'' - u'/r) (y1 y2)^2 / r^2 + (u'/r) y2^2]   (eq. 18, affine shear)

with phi = (4 pi / 3) / |det X|. So V needs u, n<xF> the radial force term -u'/r, and G0 also
u''. A pair function is jitted and maps (r, p) to (u, u', u''), p its float64 parameter array;
the driver takes it bound to p as a ``KernelSpec`` and is compiled (and cached) once per pair
function.

Cutoff. The pair function declares a far-tail bound (``TailBound``): for r >= r_min the terms
are below majorants F(r) = e^{-kappa (r - 2)} sum_k c_k r^k (k = -1..2, c_k >= 0, kappa the
decay rate). Let p be half the shortest lattice vector (found by enumerating the points no
longer than the shortest basis vector l), so the balls B(y, p) about the lattice points are
disjoint. Each F is subharmonic for kappa r >= (k + 1 + sqrt(k + 1)), so kappa r >= 5 covers
every k, and a subharmonic function at a point is at most its mean over a ball about that point.
Summing over the disjoint balls B(y, rho), rho <= p, of the points with |y| >= r_c
(kappa (r_c - rho) >= 5):

    sum_{|y| >= r_c} F(|y|) <= (3 / rho^3) int_{r_c - rho}^inf t^2 F(t) dt,

with rho = min(p, 3 / kappa), where (3 / rho^3) e^{kappa rho} is least (rho = p would overstate
the tail by ~1e5 at kappa = 16).

r_c is the smallest radius (at least r_min) for which each tail is below ``tolerance`` times a
lower bound of the sum it truncates: the same sum over the shell 0 < |y| <= 1.5 l (``SHELL``),
phi sum u for V and phi sum (-u') |y| for trace n<xF> (every term of both is positive for a
repulsion, and r_c > 1.5 l keeps the shell in the sum). A pair function may give
log u and log(-u' r) itself (``log_pair``, without underflow where kappa (r - 2) is large, or of
the positive part whose sums the tolerance refers to); else they are taken from u and u'. The
Frobenius norm of the stress tail is at most its trace tail and |n<xF>|_F >= trace / sqrt 3. G0
has no sign-definite lower bound, so its tail is held below ``tolerance`` times the stress-trace
term of the shortest basis vector and its negative, 2 phi (-u'(l)) l; ``tail_bounds`` reports
all three tails.

``PairPotential`` is the Python face: a ``Potential`` whose subclass gives a pair function, its
parameters, its tail bound and a ``Params`` class; it declares ``energy_and_stress`` as its
compiled kernel (``colloidkit.core.compiled``).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import Any, ClassVar, NamedTuple

import numba
import numpy as np
from pydantic import Field

from colloidkit.core.compiled import Kernel, KernelSpec, kernel
from colloidkit.core.interfaces import Params, Potential

SPHERE_VOLUME = 4.0 * math.pi / 3.0
_LOG_SQRT3 = 0.5 * math.log(3.0)
#: kappa r beyond which every majorant term r^k e^{-kappa r}, k <= 2, is subharmonic (> 3 + sqrt 3)
SUBHARMONIC = 5.0
#: The shell whose sum bounds each lattice sum from below: 0 < |y| <= SHELL * l (l the shortest
#: basis vector), which holds the nearest neighbours of fcc and bcc even when slightly strained.
SHELL = 1.5
#: Most candidates the shell enumeration may hold (48 MB), and most lattice points and integer
#: (n1, n2) columns a lattice sum may visit (~1 s). A flowing lattice (its basis LLL-reduced by
#: the runner) needs ~1e2 and ~1e3-1e5; a basis beyond them is so skewed or degenerate that no
#: step of the flow reaches it (a trial stage of a far too long step), or so long-ranged a
#: potential that no run could afford it. The sums then raise FloatingPointError at once, which
#: steppers answer by retrying the step shorter.
MAX_SHELL_CANDIDATES = 2_000_000
MAX_LATTICE_POINTS = 100_000_000
#: Default bound on the relative truncation error. The bound is rigorous and loose: at fcc2,
#: phi = 0.33, kappa = 2 the true error in n<xF> is 5e-12 (4e-14 at 1e-12, whose radius 19.4 a
#: instead of 17.0 a makes the sum 1.3-1.7x dearer; docs/accuracy.md).
DEFAULT_TOLERANCE = 1e-10


@numba.njit(cache=True)
def _log_terms(pair, log_pair, r: float) -> tuple[float, float]:
    """log u(r) and log(-u'(r) r): from ``log_pair`` if given, else from the pair function."""
    if log_pair is None:
        u, du, _ = pair(r)
        return math.log(u), math.log(-du * r)
    return log_pair(r)


@numba.njit(cache=True)
def _inverse_rows(x: np.ndarray) -> tuple[np.ndarray, float]:
    """Row norms of X^-1 and |det X|."""
    c00 = x[1, 1] * x[2, 2] - x[1, 2] * x[2, 1]
    c01 = x[1, 2] * x[2, 0] - x[1, 0] * x[2, 2]
    c02 = x[1, 0] * x[2, 1] - x[1, 1] * x[2, 0]
    det = x[0, 0] * c00 + x[0, 1] * c01 + x[0, 2] * c02
    inv = np.empty((3, 3))
    inv[0, 0], inv[1, 0], inv[2, 0] = c00, c01, c02
    inv[0, 1] = x[0, 2] * x[2, 1] - x[0, 1] * x[2, 2]
    inv[1, 1] = x[0, 0] * x[2, 2] - x[0, 2] * x[2, 0]
    inv[2, 1] = x[0, 1] * x[2, 0] - x[0, 0] * x[2, 1]
    inv[0, 2] = x[0, 1] * x[1, 2] - x[0, 2] * x[1, 1]
    inv[1, 2] = x[0, 2] * x[1, 0] - x[0, 0] * x[1, 2]
    inv[2, 2] = x[0, 0] * x[1, 1] - x[0, 1] * x[1, 0]
    row_norms = np.empty(3)
    for i in range(3):
        row_norms[i] = math.sqrt(inv[i, 0] ** 2 + inv[i, 1] ** 2 + inv[i, 2] ** 2) / abs(det)
    return row_norms, abs(det)


@numba.njit(cache=True)
def _geometry(x: np.ndarray) -> tuple[np.ndarray, float, float, float, np.ndarray]:
    """Row norms of X^-1, |det X|, p (half the shortest lattice vector: the balls of radius p
    about the lattice points are disjoint), the shortest basis-vector length l, and the
    half-space candidates of the shell |y| <= SHELL * l (``_shell_vectors``), which hold the
    shortest vector."""
    row_norms, det = _inverse_rows(x)
    ell = math.inf
    for i in range(3):
        ell = min(ell, math.sqrt(x[0, i] ** 2 + x[1, i] ** 2 + x[2, i] ** 2))
    shell = _shell_vectors(x, row_norms, SHELL * ell)
    shortest2 = ell * ell
    for y in shell:
        shortest2 = min(shortest2, y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
    return row_norms, det, 0.5 * math.sqrt(shortest2), ell, shell


@numba.njit(cache=True)
def _shell_vectors(x: np.ndarray, row_norms: np.ndarray, radius: float) -> np.ndarray:
    """Lattice vectors X n (rows) for n of one half space (n != 0, first nonzero entry
    positive) with |n_i| <= radius |row i of X^-1|: every point with |X n| <= radius is one of
    them or its negative, for any basis."""
    bounds = np.empty(3)
    for i in range(3):
        bounds[i] = math.floor(radius * row_norms[i] * (1.0 + 1e-12))
    if not (2.0 * bounds[0] + 1.0) * (2.0 * bounds[1] + 1.0) * (2.0 * bounds[2] + 1.0) \
            <= 2.0 * MAX_SHELL_CANDIDATES:
        raise FloatingPointError("lattice sum: basis too skewed or degenerate to enumerate")
    m = bounds.astype(np.int64)
    total = ((2 * m[0] + 1) * (2 * m[1] + 1) * (2 * m[2] + 1) - 1) // 2
    out = np.empty((total, 3))
    k = 0
    for n0 in range(0, m[0] + 1):
        for n1 in range(-m[1] if n0 > 0 else 0, m[1] + 1):
            for n2 in range(-m[2] if (n0 > 0 or n1 > 0) else 1, m[2] + 1):
                for c in range(3):
                    out[k, c] = n0 * x[c, 0] + n1 * x[c, 1] + n2 * x[c, 2]
                k += 1
    return out


@numba.njit(cache=True)
def _log_shell_sums(pair, log_pair, shell: np.ndarray, radius: float) -> tuple[float, float]:
    """log sum u(r) and log sum (-u'(r)) r over the lattice points 0 < |y| <= radius, from the
    half-space candidates ``shell`` (both halves; log-sum-exp, so that large kappa (r - 2) does
    not underflow)."""
    logs = np.full((shell.shape[0], 2), -np.inf)
    for k in range(shell.shape[0]):
        y = shell[k]
        r = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
        if r <= radius:
            logs[k, 0], logs[k, 1] = _log_terms(pair, log_pair, r)
    return _log_sum_exp(logs[:, 0]) + math.log(2.0), _log_sum_exp(logs[:, 1]) + math.log(2.0)


@numba.njit(cache=True)
def _log_sum_exp(values: np.ndarray) -> float:
    """log sum exp(values), without overflow or underflow."""
    top = values.max()
    total = 0.0
    for v in values:
        total += math.exp(v - top)
    return top + math.log(total)


@numba.njit(cache=True)
def _ball_radius(kappa: float, p: float) -> float:
    """Radius rho <= p of the balls the tail bound averages over: any rho <= p keeps them
    disjoint, and (3 / rho^3) e^{kappa rho} is least at rho = 3 / kappa."""
    return min(p, 3.0 / kappa)


@numba.njit(cache=True)
def _log_tails(coef: np.ndarray, kappa: float, det: float, rho: float, r_cut: float
               ) -> np.ndarray:
    """log of the three tail bounds (module docstring) with balls of radius rho; requires
    kappa (r_cut - rho) >= 5."""
    lo = r_cut - rho
    # K_m = e^{kappa lo} int_lo^inf t^m e^{-kappa t} dt = sum_j m!/j! lo^j / kappa^(m-j+1), m = 1..4
    k_m = np.empty(4)
    for m in range(1, 5):
        total = 0.0
        term = 1.0 / kappa ** (m + 1)  # the j = 0 term without its m!
        fact = 1.0
        for i in range(1, m + 1):
            fact *= i
        for j in range(m + 1):
            total += fact * term
            if j < m:
                fact /= j + 1
                term *= lo * kappa
        k_m[m - 1] = total
    out = np.empty(3)
    # phi (3 / p^3) e^{-kappa (lo - 2)} sum_k c_k K_{k+2}, phi = (4 pi / 3) / det
    pref = math.log(SPHERE_VOLUME / det * 3.0 / rho ** 3) - kappa * (lo - 2.0)
    for q in range(3):
        s = 0.0
        for k in range(4):
            s += coef[q, k] * k_m[k]
        out[q] = pref + math.log(s) if s > 0.0 else -math.inf
    return out


@numba.njit(cache=True)
def _deficit(log_tails: np.ndarray, log_targets: np.ndarray, with_modulus: bool) -> float:
    """max over quantities of log(tail / target); <= 0 when every tolerance is met (G0 only
    ``with_modulus``)."""
    d = max(log_tails[0] - log_targets[0], log_tails[1] + _LOG_SQRT3 - log_targets[1])
    return max(d, log_tails[2] - log_targets[2]) if with_modulus else d


@numba.njit(cache=True)
def cutoff_radius(x: np.ndarray, with_modulus: bool, pair, log_pair, kappa: float,
                  log_tol: float, coef: np.ndarray, r_min: float) -> float:
    """Smallest r_cut >= r_min meeting the relative tolerance exp(log_tol) (module docstring)
    for V and n<xF>, and for G0 ``with_modulus`` (G0's tail decays slowest: it sets the radius);
    ``coef`` (3x4) and ``kappa`` are the tail bound's majorants and decay rate."""
    _, det, p, ell, shell = _geometry(x)
    log_u, log_f = _log_shell_sums(pair, log_pair, shell, SHELL * ell)
    log_phi = math.log(SPHERE_VOLUME / det)
    # G0: the stress term of the shortest basis vector and its negative sets the scale
    log_g = math.log(2.0) + _log_terms(pair, log_pair, ell)[1]
    targets = np.array([log_tol + log_phi + log_u, log_tol + log_phi + log_f,
                        log_tol + log_phi + log_g])
    rho = _ball_radius(kappa, p)
    r = max(rho + SUBHARMONIC / kappa, SHELL * ell * (1.0 + 1e-9), r_min)
    # d(log tail)/dr lies in (-kappa, 0): the step deficit/kappa never overshoots the root
    for _ in range(200):
        d = _deficit(_log_tails(coef, kappa, det, rho, r), targets, with_modulus)
        if d <= 0.0:
            break
        r += d / kappa + 1e-12 * r
    return r


@numba.njit(cache=True)
def tail_bounds(coef: np.ndarray, kappa: float, x: np.ndarray, r_cut: float) -> np.ndarray:
    """Upper bounds on the truncated tails of V, |n<xF>|_F and |G0| beyond r_cut."""
    _, det, p, _, _ = _geometry(x)
    rho = _ball_radius(kappa, p)
    if kappa * (r_cut - rho) < SUBHARMONIC:
        return np.full(3, math.inf)
    return np.exp(_log_tails(coef, kappa, det, rho, r_cut))


@numba.njit(cache=True)
def lattice_sum(pair, x: np.ndarray, r_cut: float, with_modulus: bool = True
                ) -> tuple[float, np.ndarray, float]:
    """V, n<xF> (3x3) and G0 of the pair function ``pair`` (a spec: pair(r) = (u, u', u''))
    over lattice points 0 < |X n| < r_cut, in one pass (G0 = 0 unless ``with_modulus``).

    Integer bounds |n_i| <= r_cut |row i of X^-1| hold for any basis; along n3 only the points
    inside the sphere are visited. Points n and -n contribute equally, so half are summed.
    """
    row_norms, det = _inverse_rows(x)
    rc2 = r_cut * r_cut
    columns = (r_cut * row_norms[0] + 1.0) * (2.0 * r_cut * row_norms[1] + 1.0)
    if not columns + SPHERE_VOLUME * r_cut ** 3 / det <= MAX_LATTICE_POINTS:
        raise FloatingPointError("lattice sum: more than 1e8 lattice points or columns inside "
                                 "the cutoff (a degenerate basis, or a potential too long-ranged)")
    m1 = int(r_cut * row_norms[0])
    m2 = int(r_cut * row_norms[1])
    x3 = x[:, 2]
    c33 = x3[0] * x3[0] + x3[1] * x3[1] + x3[2] * x3[2]
    v = s11 = s22 = s33 = s12 = s13 = s23 = g0 = 0.0  # V, n<xF> entries, G0
    for n1 in range(0, m1 + 1):
        for n2 in range(-m2 if n1 > 0 else 0, m2 + 1):
            a0 = n1 * x[0, 0] + n2 * x[0, 1]
            a1 = n1 * x[1, 0] + n2 * x[1, 1]
            a2 = n1 * x[2, 0] + n2 * x[2, 1]
            b = a0 * x3[0] + a1 * x3[1] + a2 * x3[2]
            disc = b * b - c33 * (a0 * a0 + a1 * a1 + a2 * a2 - rc2)
            if disc <= 0.0:
                continue
            half = math.sqrt(disc) / c33
            lo = math.ceil(-b / c33 - half)
            hi = math.floor(-b / c33 + half)
            if n1 == 0 and n2 == 0:
                lo = max(lo, 1)
            for n3 in range(int(lo), int(hi) + 1):
                y0 = a0 + n3 * x3[0]
                y1 = a1 + n3 * x3[1]
                y2 = a2 + n3 * x3[2]
                r2 = y0 * y0 + y1 * y1 + y2 * y2
                if r2 >= rc2:
                    continue
                r = math.sqrt(r2)
                u, du, d2u = pair(r)
                f = -du * (1.0 / r)
                v += u
                s11 += f * y0 * y0
                s22 += f * y1 * y1
                s33 += f * y2 * y2
                s12 += f * y0 * y1
                s13 += f * y0 * y2
                s23 += f * y1 * y2
                if with_modulus:
                    p = y0 * y1
                    g0 += (d2u + f) * p * p / r2 - f * y1 * y1
    w = 2.0 * SPHERE_VOLUME / det
    stress = np.empty((3, 3))
    stress[0, 0], stress[1, 1], stress[2, 2] = w * s11, w * s22, w * s33
    stress[0, 1] = stress[1, 0] = w * s12
    stress[0, 2] = stress[2, 0] = w * s13
    stress[1, 2] = stress[2, 1] = w * s23
    return w * v, stress, w * g0


@numba.njit(cache=True)
def converged_sum(x: np.ndarray, with_modulus: bool, pair, log_pair, kappa: float,
                  log_tol: float, coef: np.ndarray, r_min: float
                  ) -> tuple[float, np.ndarray, float, float]:
    """``lattice_sum`` at ``cutoff_radius``: (V, n<xF>, G0, r_cut) in one compiled call; G0 is
    summed (and meets the tolerance) only ``with_modulus``."""
    r_cut = cutoff_radius(x, with_modulus, pair, log_pair, kappa, log_tol, coef, r_min)
    v, s, g0 = lattice_sum(pair, x, r_cut, with_modulus)
    return v, s, g0, r_cut


@kernel
def compiled_energy_and_stress(x: np.ndarray, args: tuple) -> tuple[float, np.ndarray]:
    """(V, n<xF>) at the time loop's cutoff: the compiled kernel of a ``PairPotential``, with
    ``args`` its ``sum_arguments()``."""
    v, s, _, _ = converged_sum(x, False, *args)
    return v, s


class PairParams(Params):
    """Base of a pair potential's parameters: the lattice sums' truncation error."""

    tolerance: float = Field(default=DEFAULT_TOLERANCE, gt=0.0, lt=1e-2, allow_inf_nan=False,
                             description="bound on the relative truncation error of the "
                                         "lattice sums")


class TailBound(NamedTuple):
    """Majorants of a pair energy's far tail: for r >= r_min (units a)

        |u|, |u' r|, |r^2 ((u'' - u'/r)/4 - u'/r)|  <=  e^{-decay (r - 2)} sum_k c_k r^k

    (k = -1, 0, 1, 2) with ``energy``, ``stress`` and ``modulus`` the coefficients c_k >= 0 of
    the three (the last bounds the G0 term for every direction of y). ``decay`` (1/a) > 0.
    """

    decay: float
    energy: tuple[float, float, float, float]
    stress: tuple[float, float, float, float]
    modulus: tuple[float, float, float, float]
    r_min: float = 0.0


class TruncationError(NamedTuple):
    """Cutoff radius and rigorous upper bounds on the dropped tails (units 3 eps psi^2 / a^2).

    ``*_rel`` divide by |V|, |n<xF>|_F and |G0| as computed with that cutoff.
    """

    r_cut: float
    energy: float
    stress: float
    modulus: float
    energy_rel: float
    stress_rel: float
    modulus_rel: float


class PairPotential(Potential):
    """A pair energy lifted to the lattice sums of eqs. 3, 6 and 18 (module docstring).

    A subclass sets ``name``, ``Params`` (a ``PairParams``), ``pair`` (a jitted function
    (r, p) -> (u, u', u'') with p the float64 array ``pair_parameters()``), optionally
    ``log_pair`` ((r, p) -> (log u, log(-u' r))), and ``tail_bound()``. Any basis of the
    lattice gives the same sums; an LLL-reduced one (``lattice.lll_reduce``) is fastest.
    """

    pair: ClassVar[Kernel]
    log_pair: ClassVar[Kernel | None] = None
    Params: ClassVar[type[PairParams]] = PairParams
    #: the methods the compiled kernel (``compiled_kernel``) computes
    compiled_methods: ClassVar[tuple[str, ...]] = ("energy_and_stress", "lattice_sums")
    #: study values and tight reference of ``tolerance`` (``colloidkit.workflows.convergence``)
    convergence_knobs: ClassVar[dict[str, dict[str, Any]]] = {
        "tolerance": {"values": (1e-4, 1e-6, 1e-9, 1e-12), "reference": 1e-14},
    }

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        for attr in ("pair", "log_pair"):
            value = vars(cls).get(attr)
            if value is not None:
                setattr(cls, attr, kernel(value))

    def __init__(self, params: PairParams) -> None:
        super().__init__(params)
        p = np.ascontiguousarray(self.pair_parameters(), dtype=np.float64)
        tail = self.tail_bound()
        self._kappa = float(tail.decay)
        self._log_tol = math.log(params.tolerance)
        self._coef = np.array([tail.energy, tail.stress, tail.modulus], dtype=np.float64)
        self._r_min = float(tail.r_min)
        self._pair = KernelSpec(self.pair, p)
        self._log_pair = None if self.log_pair is None else KernelSpec(self.log_pair, p)

    @abstractmethod
    def pair_parameters(self) -> Any:
        """The parameter array p of ``pair`` (floats, in the order ``pair`` reads them)."""

    @abstractmethod
    def tail_bound(self) -> TailBound:
        """Majorants of the pair energy's far tail (``TailBound``)."""

    def sum_arguments(self) -> tuple:
        """(pair, log_pair, decay, log tolerance, tail coefficients, r_min): the X-independent
        arguments of ``converged_sum`` after (X, with_modulus)."""
        return self._pair, self._log_pair, self._kappa, self._log_tol, self._coef, self._r_min

    def compiled_kernel(self) -> KernelSpec:
        """``energy_and_stress`` in compiled code (``colloidkit.core.compiled``)."""
        return KernelSpec(compiled_energy_and_stress, self.sum_arguments())

    def cutoff(self, lattice: np.ndarray, with_modulus: bool = True) -> float:
        """Lattice-sum radius r_cut (units a) meeting ``tolerance`` for this basis, for V and
        n<xF> and, ``with_modulus``, G0 (which needs the longest radius)."""
        x = np.ascontiguousarray(lattice, dtype=np.float64)
        return cutoff_radius(x, with_modulus, *self.sum_arguments())

    def lattice_sums(self, lattice: np.ndarray, with_modulus: bool = True
                     ) -> tuple[float, np.ndarray, float]:
        """(V, n<xF>, G0) from one pass over the lattice (G0 converged ``with_modulus``)."""
        x = np.ascontiguousarray(lattice, dtype=np.float64)
        return converged_sum(x, with_modulus, *self.sum_arguments())[:3]

    def energy(self, lattice: np.ndarray) -> float:
        """V(X), eq. 3: energy per unit volume, every lattice point but the origin, no 1/2."""
        return self.lattice_sums(lattice, with_modulus=False)[0]

    def stress(self, lattice: np.ndarray) -> np.ndarray:
        """n<xF>(X), eq. 6: symmetric 3x3, not traceless; tau_el = -n<xF>_12."""
        return self.lattice_sums(lattice, with_modulus=False)[1]

    def energy_and_stress(self, lattice: np.ndarray) -> tuple[float, np.ndarray]:
        """(V, n<xF>) from one lattice sum, cut where V and n<xF> meet the tolerance (the time
        loop's call: G0 is not needed there and would need a longer radius)."""
        v, s, _ = self.lattice_sums(lattice, with_modulus=False)
        return v, s

    def modulus(self, lattice: np.ndarray) -> float:
        """G0 = d^2V/dgamma^2 at gamma = 0 under X -> (I + gamma e1 e2^T) X (eq. 18)."""
        return self.lattice_sums(lattice)[2]

    def particle_forces(self, cell: np.ndarray, positions: np.ndarray
                        ) -> tuple[float, np.ndarray, np.ndarray]:
        """(V, F, n<xF>) of N particles at ``positions`` (N, 3) [a] in the periodic ``cell``
        (columns) [a]: ``particle_sums.converged_particle_sum`` (same tolerance as the lattice
        sums; one particle at the origin gives ``energy_and_stress(cell)`` and F = 0)."""
        from colloidkit.geometry.particle_sums import converged_particle_sum

        x = np.ascontiguousarray(cell, dtype=np.float64)
        r = np.ascontiguousarray(positions, dtype=np.float64)
        if r.ndim != 2 or r.shape[0] < 1 or r.shape[1] != 3 or x.shape != (3, 3):
            raise ValueError(f"particle_forces: need a 3x3 cell and (N, 3) positions, N >= 1; "
                             f"got {x.shape} and {r.shape}")
        v, forces, stress, _ = converged_particle_sum(x, r, *self.sum_arguments())
        return v, forces, stress

    def truncation_error(self, lattice: np.ndarray, with_modulus: bool = False
                         ) -> TruncationError:
        """Cutoff and the bounds on what it drops from V, n<xF> and G0 (absolute, relative), at
        the time loop's radius, or at G0's ``with_modulus``."""
        x = np.ascontiguousarray(lattice, dtype=np.float64)
        v, s, g0, r_cut = converged_sum(x, with_modulus, *self.sum_arguments())
        tails = tail_bounds(self._coef, self._kappa, x, r_cut)
        values = (abs(v), float(np.linalg.norm(s)), abs(g0))
        rel = [t / val if val > 0.0 else math.inf for t, val in zip(tails, values, strict=True)]
        return TruncationError(r_cut, *(float(t) for t in tails), *rel)
