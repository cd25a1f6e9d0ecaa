"""Run-time settings shared by the stages (threads)."""

from __future__ import annotations

import os


def set_threads(n: int) -> int:
    """Set numba's thread count (Snakemake's ``threads:`` does not reach numba by itself).

    Returns the count in force; asks beyond the machine are clipped to numba's maximum.
    """
    os.environ["NUMBA_NUM_THREADS_REQUESTED"] = str(n)
    import numba

    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    return n
