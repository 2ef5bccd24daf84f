"""Interfaces, hook specifications, the plugin registry and the conformance suite.

The bottom layer: it imports numpy, pydantic and pluggy only. Plugins build on these names.
"""
