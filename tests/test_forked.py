"""gunbu.forked: work in a forked second process, its results in shared arrays (issue 17)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from gunbu.errors import InputError
from gunbu.forked import Forked, can_fork, shared_array

needs_fork = pytest.mark.skipif(not can_fork(), reason="no fork here (not Linux, or other threads run)")


@needs_fork
def test_what_the_child_writes_into_a_shared_array_is_seen_here() -> None:
    out = shared_array((2, 1000), np.float64)
    pids = shared_array((1,), np.int64)

    def there() -> None:
        out[1] = np.arange(1000)
        pids[0] = os.getpid()

    with Forked(there) as job:
        out[0] = -1.0
    assert job.pid > 0 and pids[0] == job.pid != os.getpid()
    assert np.array_equal(out[1], np.arange(1000)) and (out[0] == -1.0).all()


def test_a_child_that_fails_has_its_work_done_here() -> None:
    done = shared_array((1,), np.int64)
    here = os.getpid()

    def work() -> None:
        if os.getpid() != here:
            os._exit(9)  # dies without a word
        done[0] = os.getpid()

    with Forked(work):
        pass
    assert done[0] == here


def test_an_input_error_in_the_child_is_raised_here_with_its_message() -> None:
    def work() -> None:
        raise InputError("out.bvh: cannot write the BVH file (disk full)")

    with pytest.raises(InputError, match="disk full"):
        with Forked(work):
            pass
