"""Rounding as the reference MATLAB codes round (group and role sizes of DBO and SSA)."""

import numpy as np


def round_half_up(v: float) -> int:
    """MATLAB's ``round`` for positive numbers (Python's rounds half to even)."""
    return int(np.floor(v + 0.5))
