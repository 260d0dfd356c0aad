"""Compiled kernels: every numba-compiled function of hemkit lives in this package.

Kernels take plain arrays and scalars, write into preallocated outputs, read no globals
other than compile-time constants and never validate: the Python layer does that.
"""

from __future__ import annotations

import os

import numba


def _prefer_512_bit_vectors() -> None:
    """Opt in (``HEMKIT_PREFER_512=1``) to 512-bit vectors on AVX-512 hosts.

    LLVM prefers 256-bit vectors by default. The table kernels are bound by L1/L2 bandwidth
    and zmm loads halve the load count (measured 1.2-1.4x faster at 40x40, see benchmarks/),
    but the setting is numba's, for the whole process: hemkit changes it only when asked
    (the benchmarks ask). It is set in this process's ``numba.config`` (read when numba
    creates its CPU target, at the first compilation), never in ``os.environ``, so child
    processes are unaffected; skipped if the user set NUMBA_CPU_FEATURES. If numba already
    compiled something in this process, its target machine is fixed and this has no effect.
    Only a tuning preference: results are the same.
    """
    if os.environ.get("HEMKIT_PREFER_512", "0") != "1" or os.environ.get("NUMBA_CPU_FEATURES"):
        return
    try:
        import llvmlite.binding as llb

        features = llb.get_host_cpu_features().flatten()
    except Exception:  # pragma: no cover - exotic llvmlite builds
        return
    if "+avx512f" not in features.split(","):
        return
    numba.config.CPU_FEATURES = features + ",-prefer-256-bit"


_prefer_512_bit_vectors()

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
