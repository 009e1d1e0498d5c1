"""Stepping an initialized run (DESIGN §8, §15): the FMU instances (``instances``), the
communication point and the two loops that advance it (``loop``: Python; ``cloop`` plans the C
loop of ``_stepper.c``), real-time pacing (``pacing``) and the progress bar (``progress``).

May import: the standard library, numpy, fmpy, ``freefloat.errors`` and, of the engine,
``freefloat.cosim.isolation``, ``loading``, ``changes`` and ``recording``.
"""
