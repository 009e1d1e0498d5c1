"""Changes between steps (DESIGN §8): what a scripted change acts on and how (``modifiers``:
libcosim's manipulator actions override, bias and reset on the master's value transfer), and
OSP scenario files in JSON or YAML (``scenario``).

May import: the standard library, numpy, ``freefloat.errors`` and, of the engine, only
``freefloat.cosim.loading`` (a change names a bound variable).
"""
