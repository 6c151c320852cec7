"""Make the layer-2 test scenes importable as ``layer2_scenes``."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
