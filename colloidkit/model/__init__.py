"""The scene: lattice X to its rates and instantaneous stresses (eqs. 7-17).

Imports ``colloidkit.core`` and ``colloidkit.geometry``.
"""
