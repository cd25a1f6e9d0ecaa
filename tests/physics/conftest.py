"""Fixtures of the physics tests."""

import pytest


@pytest.fixture(scope="module")
def numba_one_thread():
    """Cases of a few hundred particles: thread barriers would cost more than they save."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)
