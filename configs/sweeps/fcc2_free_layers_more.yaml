# As configs/sweeps/fcc2_free_layers.yaml, with six layers per cell ([1, 1, 6]: every layer free)
# and with three layers of four particles each ([2, 2, 3]: each layer may also deform in its
# plane), at three rates; each run is capped at 300 s of run time (flagged if not steady).
base: ../fcc2_full.yaml
set:
  constraint: {kind: free}
  run.max_cycles: 60
  run.max_wall_time_s: 300
axes:
  lattice.cells: [[1, 1, 6], [2, 2, 3]]
  flow.shear_rate: [1.0e-3, 5.5e-3, 0.1]
out: ../../runs/fcc2_free_layers_more
