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


def check_environment() -> None:
    """Environment variables numba reads at import, checked first: numba itself would print a
    traceback as a warning for a bad value and go on with its default."""
    from dfpipe.errors import InputError

    value = os.environ.get("NUMBA_NUM_THREADS")
    if value is not None:
        try:
            ok = int(value.strip()) >= 1
        except ValueError:
            ok = False
        if not ok:
            raise InputError(f"{value!r} is not a whole number of threads >= 1 (unset it to use every core)",
                             file="environment", key="NUMBA_NUM_THREADS")
