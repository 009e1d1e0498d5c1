"""The one compiled part of the Python package: the master's stepping loop
(freefloat/cosim/stepping/_stepper.c). Optional: without a C compiler the package installs and
the master steps in Python, with the same results (freefloat/cosim/stepping/cloop.py)."""

import sys

from setuptools import Extension, setup

# No fused multiply-add: the loop's x * factor + offset must round as numpy's does.
args = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]

setup(ext_modules=[Extension("freefloat.cosim.stepping._stepper",
                             ["freefloat/cosim/stepping/_stepper.c"],
                             optional=True, extra_compile_args=args)])
