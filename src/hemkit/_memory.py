"""64-byte-aligned arrays for the kernels' operands.

NumPy guarantees only 16-byte alignment. The table kernels stream their operands with
512-bit loads; measured on the project's machine, the 40x40 shifted step takes ~230 ns with
64-byte-aligned operands and ~430 ns without (loads split across cache lines).
"""

from __future__ import annotations

import numpy as np

ALIGN = 64


def aligned_empty(shape, dtype=np.float64) -> np.ndarray:
    """An uninitialised C-contiguous array whose data start on a 64-byte boundary."""
    shape = tuple(np.atleast_1d(shape)) if not isinstance(shape, tuple) else shape
    dtype = np.dtype(dtype)
    n = int(np.prod(shape)) if shape else 1
    buf = np.empty(n * dtype.itemsize + ALIGN, dtype=np.uint8)
    start = (-buf.ctypes.data) % ALIGN
    return buf[start : start + n * dtype.itemsize].view(dtype).reshape(shape)


def aligned_copy(a) -> np.ndarray:
    """A 64-byte-aligned C-contiguous float64 copy of ``a``."""
    a = np.asarray(a, dtype=np.float64)
    out = aligned_empty(a.shape)
    out[...] = a
    return out


def padded_length(n: int, itemsize: int = 8) -> int:
    """``n`` rounded up to whole 64-byte lines."""
    per = ALIGN // itemsize
    return -(-n // per) * per
