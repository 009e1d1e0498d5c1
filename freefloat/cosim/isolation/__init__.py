"""FMUs in processes of their own (``--isolate``, DESIGN §16): ``client`` is the master's side
(``RemoteSlave``, the FMU2Slave calls over a pipe), ``server`` the process that loads the FMU
(``python -m freefloat.cosim.isolation.server``).

May import: the standard library, fmpy (in the server) and ``freefloat.errors``; nothing else
of the engine, so that every other folder may lean on it.
"""
