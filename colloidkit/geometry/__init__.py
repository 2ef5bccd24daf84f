"""Tensors on the symmetric-traceless basis, lattices and cell geometry, and the lattice-sum
driver that lifts a compiled pair function to V, n<xF> and G0 (units a).

Imports ``colloidkit.core`` only.
"""
