"""Figures drawn from run directories on disk, never from a live engine.
"""
