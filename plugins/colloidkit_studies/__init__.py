"""The seed paper's studies as a plugin: ``colloidkit reproduce`` and ``colloidkit beyond``.

Registered through ``colloidkit_register_commands`` like any third party's commands; the
framework never imports this package.
"""
