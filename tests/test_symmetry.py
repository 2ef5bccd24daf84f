"""SymmetryWatch: departures from a round-off-level hold of an allowed entry of G."""

from __future__ import annotations

import numpy as np

from colloidkit.engine.symmetry import DEPARTURE_LEVEL, HOLD_FLOOR, SymmetryWatch, watched_entries

LATERAL = np.zeros((3, 3), dtype=bool)
LATERAL[2, 1] = True


def _g(lateral: float) -> np.ndarray:
    g = np.zeros((3, 3))
    g[0, 1] = 1.0  # the imposed shear is not watched
    g[2, 1] = lateral
    return g


def _feed(watch: SymmetryWatch, values) -> None:
    for k, v in enumerate(values):
        watch.update(float(k), _g(v), 1.0)


def test_growth_out_of_a_hold_is_one_departure():
    """Held at round-off, then an unstable mode grows e-fold per step to O(1): one departure,
    at the step that crosses DEPARTURE_LEVEL; it then returns to the line and leaves again."""
    watch = SymmetryWatch(LATERAL)
    growth = 1e-17 * np.exp(np.arange(45))
    _feed(watch, [1e-17, -3e-18, 2e-17, *growth, 0.3, 1e-16, 1e-17, 4e-17, *growth])
    assert len(watch.departure_times) == 2
    first = 3 + int(np.argmax(growth > DEPARTURE_LEVEL))
    assert watch.departure_times[0] == float(first)


def test_zero_crossings_and_short_dips_are_not_holds():
    """A relaxation rate that changes sign passes zero in one or two steps, however close to
    zero it lands: no hold, no departure. A large relaxation that never sat at zero neither."""
    watch = SymmetryWatch(LATERAL)
    _feed(watch, [0.2, 0.01, 1e-12, -0.01, -0.2, 1e-15, 0.0, 0.3, 0.0])
    assert watch.departure_times == []
    _feed(watch, np.sin(0.3 * np.arange(200)))
    assert watch.departure_times == []


def test_a_hold_that_never_leaves_and_a_reset_hold_count_nothing():
    watch = SymmetryWatch(LATERAL)
    _feed(watch, [HOLD_FLOOR / 2] * 20)  # a stable straight path: held for ever
    assert watch.departure_times == []
    watch.reset()  # a deliberate kick moves the lattice off: not round-off's departure
    _feed(watch, [1e-3 * DEPARTURE_LEVEL, 10 * DEPARTURE_LEVEL])
    assert watch.departure_times == []


def test_scale_makes_the_floor_relative():
    """The same G in a run 1e6 times faster is far above the floor: no hold."""
    watch = SymmetryWatch(LATERAL)
    for k, v in enumerate([1e-13] * 5 + [1e-2]):
        watch.update(float(k), _g(v), 1e-6)
    assert watch.departure_times == []


def test_watched_entries_are_the_constraints_allowed_motions(builtin_registry):
    from colloidkit.model.scene import linear_relaxation_basis

    constraint = builtin_registry.get("constraint", "base")()
    mask = watched_entries(linear_relaxation_basis(constraint))
    expected = np.zeros((3, 3), dtype=bool)
    expected[0, 0] = expected[1, 1] = expected[2, 2] = expected[2, 1] = True
    np.testing.assert_array_equal(mask, expected)
