"""Numbers as 3D Studio writes them: fixed decimals, trailing zeros and negative zero dropped."""

from __future__ import annotations

import numpy as np

from demokit.errors import InputError


def fixed(x: float, decimals: int, kind: str) -> str:
    """``x`` with ``decimals`` places (``%f`` is 6), stripped; non-finite values are refused."""
    x = float(x)
    if not np.isfinite(x):
        raise InputError(f"cannot write {x} to {kind} file: numbers must be finite")
    s = f"{x:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s
