"""``python -m colloidkit``: the ``colloidkit`` command (e.g. with another tree on PYTHONPATH)."""

from colloidkit.cli import main

main()
