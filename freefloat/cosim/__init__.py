"""The co-simulation engine: one run of an SSP variant on its FMUs (DESIGN §8).

A run takes the path of the folders, each a topic of its own:

    loading/     the archive opened safely, the system description read, users' FMUs put in
                 place of components and checked, components bound to their FMUs (variables,
                 units, parameter values), the transfer schedule and the buffers it moves
                 values through: a pipeline of stages, each entered once (loading/pipeline.py)
    isolation/   FMUs in processes of their own (--isolate, DESIGN §16): the master's side,
                 the server process and the framing both speak
    changes/     what a scripted change acts on (libcosim's manipulator actions) and OSP
                 scenario files
    recording/   the record in bounded memory, its writers (memory, Parquet, CSV, JSON), the
                 result of a run and its files read back (DESIGN §15)
    stepping/    the FMU instances, the communication point, the Python and C loops, pacing
                 and progress

and ``master.py`` puts them together (``access.py``: reading and changing a run between its
steps).

May import: the standard library, numpy, lxml, fmpy, pyarrow (only to write and read result
files) and ``freefloat.errors``. It imports nothing from ``freefloat.study``,
``freefloat.report`` or ``freefloat.cli``. Inside, a folder imports only the folders before it
in the list below (tests/py/test_layout.py walks every module's imports to keep it so):
isolation, loading, changes, recording, stepping; ``master`` and ``access`` import any.
"""

import os as _os

# One BLAS thread (unless the user chose otherwise, before numpy is loaded): the engine's
# numpy work is on vectors of a few hundred values, where OpenBLAS's pool only spins, burning
# a second core through the import and the loading (bench/bench_master.py prints CPU beside
# wall time); a study runs one process per core and would pay it in every one.
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_name, "1")


def _import_fmpy() -> None:
    """fmpy, imported once here without its one subprocess: on Linux it finds the C library
    (for calloc and free) with ctypes.util.find_library("c"), which runs `/sbin/ldconfig -p`
    and reads its output (10-25 ms of every run's start, and a process). With glibc that
    library is libc.so.6, the one this process already runs on; elsewhere fmpy looks as it
    does. Without fmpy (the build's system Python) nothing is imported."""
    import sys

    if "fmpy" in sys.modules or not sys.platform.startswith("linux"):
        return
    try:
        glibc = bool(_os.confstr("CS_GNU_LIBC_VERSION"))
    except (ValueError, OSError):
        glibc = False
    import ctypes.util

    find = ctypes.util.find_library
    if glibc:
        ctypes.util.find_library = lambda name: "libc.so.6" if name == "c" else find(name)
    try:
        import fmpy  # noqa: F401
    except ImportError:
        pass
    finally:
        ctypes.util.find_library = find


_import_fmpy()
