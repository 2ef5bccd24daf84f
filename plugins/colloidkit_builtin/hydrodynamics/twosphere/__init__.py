"""Exact two-sphere resistance scalars (equal spheres) and the 22x22 pair resistance matrix.

Kim & Karrila normalisation: A/6πa, B/4πa², C/8πa³, G/4πa², H/8πa³, M/(20/3)πa³; argument
s = r/a.  `resistance_scalars` / `interpolate_scalars` read the generated table (numba-friendly
arrays from `table_arrays`); `pair_resistance_matrix(_nb)` builds f = R v for two spheres.
The series machinery (`series`, `recurrences`) is only needed to regenerate the table.
"""

from colloidkit_builtin.hydrodynamics.twosphere.assemble import (
    pair_resistance_matrix,
    pair_resistance_matrix_nb,
    sphere_one_blocks_nb,
)
from colloidkit_builtin.hydrodynamics.twosphere.asymptotic import (
    CONTACT_CONSTANTS,
    LUBRICATION,
    asymptotic_scalars,
)
from colloidkit_builtin.hydrodynamics.twosphere.table import (
    SCALAR_NAMES,
    interpolate_scalars,
    interpolate_scalars_into,
    resistance_scalars,
    table_arrays,
    table_metadata,
)

__all__ = [
    "SCALAR_NAMES",
    "LUBRICATION",
    "CONTACT_CONSTANTS",
    "asymptotic_scalars",
    "resistance_scalars",
    "interpolate_scalars",
    "interpolate_scalars_into",
    "table_arrays",
    "table_metadata",
    "pair_resistance_matrix",
    "pair_resistance_matrix_nb",
    "sphere_one_blocks_nb",
]
