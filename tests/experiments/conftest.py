"""Make the tests-only toy experiment importable as ``exp_toy`` (also in worker processes)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
