"""How far apart two states of N particles in a periodic cell are, as configurations: the test
of whether a run with several particles per cell has come back to where it was (a periodic
orbit), up to lattice translations, a common translation and relabelling."""

from __future__ import annotations

import itertools

import numpy as np

#: Relative mismatch of two cells below which they are taken to span the same lattice (the
#: cell follows the imposed shear exactly; integration error is ~1e-9 of its entries).
SAME_LATTICE_TOL = 1e-6
_IMAGES = np.array(list(itertools.product((-1, 0, 1), repeat=3)), dtype=float)


def same_lattice(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether cells a and b (columns) span the same lattice: b = a U, U unimodular."""
    u = np.rint(np.linalg.solve(a, b))
    if abs(abs(np.linalg.det(u)) - 1.0) > 1e-9:
        return False
    return bool(np.abs(a @ u - b).max() <= SAME_LATTICE_TOL * np.abs(a).max())


def configuration_distance(cell_a: np.ndarray, pos_a: np.ndarray, cell_b: np.ndarray,
                           pos_b: np.ndarray) -> float | None:
    """Largest distance [a] from a particle of state a to the nearest particle of state b, both
    taken relative to their particle 0 and compared modulo the lattice of cell_a (minimum image
    over the 27 neighbouring cells of an LLL-reduced cell); None if the cells span different
    lattices (the states cannot be the same periodic configuration)."""
    if not same_lattice(cell_a, cell_b):
        return None
    da = np.asarray(pos_a, float) - pos_a[0]
    db = np.asarray(pos_b, float) - pos_b[0]
    inv = np.linalg.inv(cell_a)
    diff = (da[:, None, :] - db[None, :, :]) @ inv.T  # fractional, (Na, Nb, 3)
    diff -= np.rint(diff)
    cart = (diff[:, :, None, :] + _IMAGES[None, None]) @ cell_a.T  # (Na, Nb, 27, 3)
    nearest = np.sqrt(np.einsum("abkc,abkc->abk", cart, cart)).min(axis=(1, 2))
    return float(nearest.max())


def lattice_return(cell: np.ndarray, strain: float, max_multiple: int = 8) -> int | None:
    """Smallest k <= max_multiple for which simple shear by k * strain maps the lattice of
    ``cell`` onto itself (a supercell may need several periods of its primitive lattice);
    None if none does."""
    for k in range(1, max_multiple + 1):
        shear = np.eye(3)
        shear[0, 1] = k * strain
        if same_lattice(cell, shear @ cell):
            return k
    return None
