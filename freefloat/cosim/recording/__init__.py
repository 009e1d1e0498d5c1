"""Recording a run (DESIGN §15): the run's record, its metadata (``record``), the bounded buffer
of recorded columns and the running sums of eq. 28 (``recorder``), the interface it writes to
(``writer``) and its writers (``sinks``: memory, Parquet, CSV, JSON), the in-memory result
(``result``) and the files of any run read back (``resultfile``).

May import: the standard library, numpy, pyarrow, ``freefloat.errors`` and, of the engine,
``freefloat.cosim.loading`` and ``freefloat.cosim.changes`` (the columns that changes show).
"""
