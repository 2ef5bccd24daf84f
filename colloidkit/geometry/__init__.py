"""Tensors on the symmetric-traceless basis, lattices and cell geometry (units a).

Imports ``colloidkit.core`` only.
"""
