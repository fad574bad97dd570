"""``python -m baselines.bench`` is ``lfd-bench``."""

import sys

from baselines.bench.cli import main

sys.exit(main())
