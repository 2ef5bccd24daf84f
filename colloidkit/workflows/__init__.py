"""What users run above the engine: the run store (run -> summary -> files), sweeps,
convergence studies, static properties, yield stress.
"""
