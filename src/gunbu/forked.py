"""Work run beside the show's process on the other core, in a forked child (issue 16).

After the bake, the dancers' BVH files and the lighting's cue list and QLC+ workspace need only
what the show's process already holds, and nothing else needs them: a forked child (which shares
the baked arrays, copy-on-write) writes them while this process writes scene.glb. The child
returns its small result (the ``files`` entries) as JSON through a pipe and leaves by
``os._exit``, so the run's clean-ups (the temporary output folder) stay the parent's.

Only where forking is safe and useful: Linux, and no other Python thread in the process (a thread
holding a lock at the fork would leave it held in the child; with the sound rendering on a thread
both cores are busy anyway). Anywhere else, and whenever the child fails, the work is done in this
process, so its errors surface as usual.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
from collections.abc import Callable
from typing import Any

# False in a long-lived process with threads Python does not see (a Ray worker's gRPC threads).
FORK_ALLOWED = True


def can_fork() -> bool:
    return FORK_ALLOWED and sys.platform.startswith("linux") and threading.active_count() == 1


class Forked:
    """``work()`` (returning a JSON-able value) started in a forked child; :meth:`result` waits for
    it, or runs ``work`` here when there was no child or it failed."""

    def __init__(self, work: Callable[[], Any]) -> None:
        self.work = work
        self.pid: int | None = None
        self.fd: int | None = None
        if can_fork():
            self._start()

    def _start(self) -> None:
        try:
            r, w = os.pipe()
        except OSError:
            return
        try:
            pid = os.fork()
        except OSError:
            os.close(r)
            os.close(w)
            return
        if pid == 0:  # the child: never returns into the parent's code
            code = 1
            try:
                os.close(r)
                data = json.dumps(self.work()).encode("utf-8")
                with os.fdopen(w, "wb") as out:
                    out.write(data)
                code = 0
            except BaseException:  # redone by the parent, which reports the error
                pass
            finally:
                os._exit(code)
        os.close(w)
        self.pid, self.fd = pid, r

    def result(self) -> Any:
        if self.pid is not None and self.fd is not None:
            chunks = []
            with os.fdopen(self.fd, "rb") as f:
                self.fd = None
                chunks.append(f.read())
            _, status = os.waitpid(self.pid, 0)
            self.pid = None
            if os.waitstatus_to_exitcode(status) == 0:
                try:
                    return json.loads(b"".join(chunks).decode("utf-8"))
                except ValueError:
                    pass
        return self.work()

    def cancel(self) -> None:
        """Stop the child (the run failed or was interrupted)."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None
        if self.pid is not None:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except OSError:
                pass
            os.waitpid(self.pid, 0)
            self.pid = None
