"""Loading a run: from an SSP archive (and users' FMUs) to everything the stepping loop needs,
checked before any FMU is instantiated (DESIGN §8, §16).

The stages, each one module entered once, its output the next stage's input
(``pipeline.load_run``): ``archive`` (the zip and every XML document checked, the variant's
FMUs extracted) → ``ssp`` (the system description) → ``replace`` (users' FMUs in place of
components, every connector checked) → ``binding`` (variables, units with ``units``,
parameter values) → ``graph`` (the transfer schedule from declared feedthrough) → ``buffers``
(the vectors and operations of the loop). ``limits`` checks what a run may ask for.

May import: the standard library, numpy, lxml, fmpy, ``freefloat.errors`` and, of the engine,
only ``freefloat.cosim.isolation`` (which components run isolated is decided while loading).
"""
