"""``python -m baselines.bench`` is ``lfd-bench``."""

import sys

from baselines.bench.cli import main

if __name__ == "__main__":  # importing the module (as autosummary does) runs nothing
    sys.exit(main())
