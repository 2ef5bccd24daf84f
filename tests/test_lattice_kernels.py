"""The compiled geometry checks of the time loop against the LLL-based reference."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_unimodular

from colloidkit.geometry import lattice as lat
from colloidkit.geometry.lattice_kernels import cell_volume, shortest_vector_length


@pytest.mark.parametrize("kind", lat.NAMED_KINDS)
@pytest.mark.parametrize("phi", [0.05, 0.33, 0.5])
def test_shortest_vector_is_the_nearest_neighbour_distance_in_any_basis(kind, phi):
    x = lat.build(kind, phi)
    d = lat.nearest_neighbour_distance(x)
    rng = np.random.default_rng(7)
    sheared = (np.eye(3) + 0.9 * np.eye(3, k=1)) @ x  # strained, unreduced: another lattice
    for basis, expected in [(x, d), (sheared, lat.nearest_neighbour_distance(sheared))]:
        assert shortest_vector_length(basis) == pytest.approx(expected, rel=1e-12)
        for _ in range(4):
            skewed = basis @ random_unimodular(rng)
            assert shortest_vector_length(skewed) == pytest.approx(expected, rel=1e-12)


def test_cell_volume_is_the_volume_per_sphere():
    x = lat.build("fcc2", 0.33)
    assert cell_volume(x) == pytest.approx(lat.SPHERE_VOLUME / 0.33, rel=1e-14)
    assert cell_volume(x[:, ::-1].copy()) == pytest.approx(cell_volume(x), rel=1e-14)
