"""The one compiled part of the Python package: the master's stepping loop
(freefloat/cosim/_stepper.c). Optional: without a C compiler the package installs and the master
steps in Python, with the same results (freefloat/cosim/stepper.py)."""

import sys

from setuptools import Extension, setup

# No fused multiply-add: the loop's x * factor + offset must round as numpy's does.
args = [] if sys.platform == "win32" else ["-O2", "-ffp-contract=off"]

setup(ext_modules=[Extension("freefloat.cosim._stepper", ["freefloat/cosim/_stepper.c"],
                             optional=True, extra_compile_args=args)])
