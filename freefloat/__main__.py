import sys

from freefloat.cli import main

sys.exit(main())
