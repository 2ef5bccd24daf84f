"""What a trajectory means: steady state, orbit stability (Floquet), uncertainty, rheology.

Imports the layers below it (core, geometry, model); never the engine that produces trajectories.
"""
