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


# ---------------------------------------------------------------------------- size checks
#: Set to False (or set the environment variable HEMKIT_MEMORY_CHECK=0) to skip the
#: refusal of allocations larger than the available memory; see :func:`allow_large_allocations`.
MEMORY_CHECK = True


def available_bytes() -> int | None:
    """Memory this process can still allocate [bytes]: MemAvailable, capped by a cgroup limit.

    None if the platform reports neither.
    """
    found = []
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    found.append(int(line.split()[1]) * 1024)
                    break
    except OSError:
        pass
    for limit, usage in (
        ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
        ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes"),
    ):
        try:
            with open(limit, encoding="ascii") as fh:
                lim = fh.read().strip()
            with open(usage, encoding="ascii") as fh:
                used = int(fh.read().strip())
        except (OSError, ValueError):
            continue
        if lim.isdigit() and int(lim) < 1 << 60:
            found.append(max(int(lim) - used, 0))
        break
    if not found:
        try:
            import os

            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    return min(found)


def format_bytes(n: float) -> str:
    """``n`` bytes as a short string with a binary unit (e.g. '74.5 GiB')."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024:
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.3g} TiB"


def _enabled() -> bool:
    import os

    return MEMORY_CHECK and os.environ.get("HEMKIT_MEMORY_CHECK", "1") != "0"


def check_memory(parts: dict[str, float], *, hint: str = "") -> float:
    """Refuse (ParameterError) when the estimated ``parts`` [bytes] exceed the available memory.

    Parameters
    ----------
    parts : dict of str to float
        What will be allocated (e.g. ``{"grid 100000 x 100000": 8e10}``) and its size [bytes].
    hint : str
        How to make the job smaller (appended to the message).

    Returns
    -------
    float
        The total estimate [bytes].
    """
    from .exceptions import ParameterError

    total = float(sum(parts.values()))
    if not _enabled():
        return total
    avail = available_bytes()
    if avail is None or total <= avail:
        return total
    detail = ", ".join(f"{k}: {format_bytes(v)}" for k, v in parts.items() if v >= 0.01 * total)
    raise ParameterError(
        f"this needs about {format_bytes(total)} of memory ({detail}) but {format_bytes(avail)} is "
        f"available{'; ' + hint if hint else ''}; to try anyway pass --no-memory-check "
        "(API: hemkit._memory.allow_large_allocations())"
    )


class allow_large_allocations:  # noqa: N801 - used like a function (context manager)
    """Context manager that disables :func:`check_memory` (for experts who know better)."""

    def __enter__(self):
        global MEMORY_CHECK
        self._old, MEMORY_CHECK = MEMORY_CHECK, False
        return self

    def __exit__(self, *exc):
        global MEMORY_CHECK
        MEMORY_CHECK = self._old
        return False


def grid_bytes(n_interaction: int, n_coercive: int, n_components: int = 1) -> float:
    """Bytes a model holds per grid: weights, state and its BDF2 copy, kernel work arrays."""
    return 8.0 * n_interaction * n_coercive * (1 + 4 * n_components)


def table_bytes(layout: str, n_interaction: int, n_coercive: int, n_levels: int, n_components: int = 1):
    """Bytes of a coefficient table (2 planes per 180-degree cell, 6 for 90-degree) and its rows."""
    rows = n_levels * n_interaction if layout == "naive" else n_levels + n_interaction
    planes = 2 if n_components == 1 else 6
    return 8.0 * rows * (n_coercive * planes + 1)


def signal_bytes(n_times: int, n_rows: int) -> float:
    """Bytes of time series with ``n_rows`` rows (inputs, outputs, integrals, copies)."""
    return 8.0 * n_times * n_rows
