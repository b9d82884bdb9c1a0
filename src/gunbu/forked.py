"""Work done by a forked second process while this one does other work (issue 17: the second core).

A 20-minute show with 64 dancers is minutes of numpy work that splits by dancer: the bake's foot
lock and the BVH files. :class:`Forked` runs one part in a child made by ``os.fork`` (it sees this
process's memory as it was, without copying it) while the block it guards runs here, and waits for
it when the block ends. What the child computes comes back through :func:`shared_array`s, made
before the fork; a file it writes is simply there.

No fork where it is not Linux, or while another thread runs (the sound's render: forking a process
with threads risks locks they hold, and the synthesiser has the other core then): the work is then
done here when the block ends, the same numbers, one after the other. A child that fails with an
``InputError`` (a file it cannot write) makes it raise here with the same message; one that fails
otherwise or dies has its work done again here, so its partial results must be written over whole.
"""

from __future__ import annotations

import mmap
import os
import signal
import sys
import threading
from collections.abc import Callable
from types import TracebackType

import numpy as np

from gunbu.errors import InputError

# The child's exit status for an InputError (its message follows through the pipe), and for anything else.
_INPUT_ERROR = 3
_FAILED = 4


def can_fork() -> bool:
    """Whether :class:`Forked` makes a second process here (Linux, no other thread running)."""
    return sys.platform == "linux" and threading.active_count() == 1


def shared_array(shape: tuple[int, ...], dtype: type | np.dtype) -> np.ndarray:
    """A zeroed array in memory shared with the children forked after it (anonymous ``mmap``), so
    what a :class:`Forked` child writes into it is seen here; freed with the array."""
    size = int(np.prod(shape)) * np.dtype(dtype).itemsize
    if not can_fork() or size == 0:
        return np.zeros(shape, dtype=dtype)
    buffer = mmap.mmap(-1, size, flags=mmap.MAP_SHARED | mmap.MAP_ANONYMOUS)
    return np.frombuffer(buffer, dtype=dtype).reshape(shape)


class Forked:
    """``work()`` in a forked child while the ``with`` block runs here (see the module docstring)."""

    def __init__(self, work: Callable[[], object]) -> None:
        self.work = work
        self.pid = 0
        self._pipe = -1

    def __enter__(self) -> Forked:
        if not can_fork():
            return self
        read_fd, write_fd = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: work, say what went wrong, and leave without the parent's exit work
            status = 0
            try:
                os.close(read_fd)
                self.work()
            except InputError as e:
                os.write(write_fd, str(e).encode("utf-8", "replace"))
                status = _INPUT_ERROR
            except BaseException:
                status = _FAILED
            finally:
                os._exit(status)
        os.close(write_fd)
        self.pid, self._pipe = pid, read_fd
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None
    ) -> None:
        if not self.pid:
            if kind is None:
                self.work()
            return
        if kind is not None:  # the block failed: the child's work is not wanted
            os.kill(self.pid, signal.SIGKILL)
        with os.fdopen(self._pipe, "rb") as pipe:
            message = pipe.read().decode("utf-8", "replace")
        status = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        if kind is not None:
            return
        if status == _INPUT_ERROR:
            raise InputError(message)
        if status != 0:
            self.work()
