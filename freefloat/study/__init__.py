"""Studies: many runs of the engine on a Dask cluster (DESIGN §10).

Owns the study file and its cases (``spec``), the physically consistent target generator
(``target``), the sweep that prepares a study and gathers its rows (``sweep``), the bounded,
batched submission of its runs (``submit``), the worker side that runs a batch of cases
(``worker``), the Parquet result store (``store``) and the study's summary
figures and table (``summary``).

May import: ``freefloat.cosim`` (a run is one engine run, nothing else), ``freefloat.report``
(the figures of merit and plot helpers), ``freefloat.errors``, Dask and pyarrow. Never
``freefloat.cli``.
"""
