import sys

from freefloat.cli.main import main

sys.exit(main())
