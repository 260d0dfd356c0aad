"""Compiled kernels: every numba-compiled function of hemkit lives in this package.

Kernels take plain arrays and scalars, write into preallocated outputs, read no globals
other than compile-time constants and never validate: the Python layer does that.
"""

from __future__ import annotations

import numba

__all__ = ["FASTMATH", "jit"]

#: NaN-safe fast-math flags: reassociation lets LLVM vectorise the reductions, but NaN
#: and inf keep their IEEE meaning (no ``nnan``/``ninf``), so bad values still surface.
FASTMATH = frozenset({"nsz", "arcp", "contract", "afn", "reassoc"})


def jit(func=None, **options):
    """Compile ``func`` with hemkit's kernel options (cache, nogil, NaN-safe fastmath)."""
    opts = {"cache": True, "nogil": True, "fastmath": set(FASTMATH)}
    opts.update(options)
    if func is None:
        return numba.njit(**opts)
    return numba.njit(**opts)(func)
