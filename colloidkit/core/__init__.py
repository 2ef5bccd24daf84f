"""Interfaces, hook specifications, the plugin registry and compiled-kernel types.

The bottom layer: numpy, pydantic and pluggy, and numba for the kernel types of
``core.compiled`` (imported only where compiled code is used). Plugins build on these names.
"""
