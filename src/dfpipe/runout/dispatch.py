"""Each particle loop is compiled twice: serial (cached on disk) and parallel (not
cached: concurrent cache writes race). Launching a parallel region costs far more than a
small loop on a loaded 2-core machine, so runs below ``PARALLEL_MIN`` particles use the
serial build; the parallel build is only compiled when a large run first needs it."""

from __future__ import annotations

import numba as nb

PARALLEL_MIN = 20000
_state = {"parallel": False}


def use_parallel(n_particles: int) -> None:
    _state["parallel"] = n_particles >= PARALLEL_MIN and nb.get_num_threads() > 1


class _Dual:
    def __init__(self, fn, **opts):
        self.ser = nb.njit(cache=True, **opts)(fn)
        self.par = nb.njit(parallel=True, cache=False, **opts)(fn)
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__

    def __call__(self, *args):
        return (self.par if _state["parallel"] else self.ser)(*args)


def particle_loop(fastmath: bool = True):
    """Decorator for a loop over particles written with ``numba.prange``."""
    return lambda fn: _Dual(fn, fastmath=fastmath)
