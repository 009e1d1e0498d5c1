"""The co-simulation engine: one run of an SSP variant on its FMUs (DESIGN §8).

Owns the safe opening of archives and XML (``archive``), the system description (``ssp``),
binding components, units and parameter values (``binding``, ``units``), users' FMUs in place
of components and their check (``replace``), the transfer schedule (``graph``), the FMU
instances (``instances``; isolated ones behind a server process: ``isolate``,
``fmu_server``), the stepping loops (``stepper`` and
the C loop ``_stepper.c``; ``pacing`` for real time), changes between steps (``modifiers``,
``scenario``), the record in bounded memory and its files (``recorder``, read back by
``resultfile``; DESIGN §15) and the master that puts them together (``master``).

May import: the standard library, numpy, lxml, fmpy, pyarrow (only to write and read result
files) and ``freefloat.errors``. It imports
nothing from ``freefloat.study``, ``freefloat.report`` or ``freefloat.cli``
(tests/py/test_layout.py walks every module's imports to keep it so).
"""
