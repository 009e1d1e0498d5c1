"""The command line ``freefloat``: ``main`` parses and dispatches (``main``), each command is
a function of ``commands``.

May import every other part of the package; nothing imports it but ``freefloat.__main__``.
"""

from freefloat.cli.main import main

__all__ = ["main"]
