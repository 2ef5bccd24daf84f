"""What users run above the engine: sweeps, convergence studies, static properties, yield stress.
"""
