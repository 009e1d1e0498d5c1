"""FMUs in processes of their own (``--isolate``, DESIGN §16): ``client`` is the master's side
(``RemoteSlave``, the FMU2Slave calls over a pipe), ``server`` the process that loads the FMU
(``python -m freefloat.cosim.isolation.server``), ``protocol`` what a parent and its child
process share (the framing, the child's end with its parent, the meaning of its exit code;
the study's runner processes speak it too).

May import: the standard library, fmpy (in the server) and ``freefloat.errors``; nothing else
of the engine, so that every other folder may lean on it.
"""
