"""Figures drawn from run directories on disk, never from a live engine.

The entry point is ``colloidkit.plots.figures.plot_directory``; each figure family has its own
module (see ``colloidkit.plots.figures``).
"""
