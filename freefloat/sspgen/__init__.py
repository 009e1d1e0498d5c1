"""The SSP generator and packager: an SSP 1.0 archive made from FMUs and a system table.

Owns reading the table (ssp/system.toml) against the FMUs' modelDescription.xml (``system``),
writing the .ssd variants and .ssv sets (``writer``; ``writer.write_archives`` is the Python
entry point) and zipping them with the FMUs into an archive of every variant and one archive
per variant (``package``). The build runs ``python3 -m freefloat.sspgen.writer`` and
``python3 -m freefloat.sspgen.package``; a robot the build never saw gets its archive from the
same code at run time. ``fmi3`` and ``ssp2`` make the SSP 2.0 archive of the FMI 3.0 FMUs
from the same table (``python3 -m freefloat.sspgen.ssp2``).

May import: the standard library only (the build runs it with the system's Python, before
``.venv`` exists) and ``freefloat.errors`` (its GenerateError and PackageError; that module
imports nothing); nothing else of ``freefloat``.
"""
