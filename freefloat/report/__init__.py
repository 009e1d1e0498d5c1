"""Reporting: figures of merit, tables and figures of runs.

Owns the RMS of eq. 28 and the target's true parameters (``analysis``), CSV and plots
(``plots``) and the Table 4 scenario with its table and figures (``table4``).

May import: ``freefloat.cosim`` (to run and read results), ``freefloat.errors``, numpy and
matplotlib. Never ``freefloat.study`` or ``freefloat.cli``.
"""
