"""The DOF count in a process of its own, so that a long count never holds the server.

A count on a large sheet holds the Python interpreter for seconds; in the server's process
it would stall edits and simulation frames.  :class:`DofWorker` starts ``python -m
origami.gui.dof_worker`` (a plain child process: nothing of the server's own ``__main__`` is
imported again) and sends it the prepared count (:func:`origami.gui.derived.dof_input`)
over its stdin as length-prefixed pickles; the answer comes back on its stdout.  The worker
ends when its stdin closes, so it never outlives the server, even a killed one.  The worker
runs at a lower OS priority (nice + :data:`DOF_NICE`): on a machine with few cores a count
takes the processor only when the server's edits, frames and steps leave it idle.

Examples
--------
>>> import io
>>> buf = io.BytesIO()
>>> write_message(buf, {"a": 1})
>>> _ = buf.seek(0)
>>> read_message(buf)
{'a': 1}
"""

from __future__ import annotations

import os
import pickle
import struct
import subprocess
import sys
import threading
from typing import Any

__all__ = ["DOF_NICE", "DofWorker", "read_message", "write_message"]

#: How much nicer (lower priority) the worker runs than the server (the stepping thread
#: runs at nice + 5, :data:`origami.gui.stepping.STEP_NICE`: a count yields to it too).
DOF_NICE = 10

_LEN = struct.Struct("<Q")


def write_message(fh, obj: Any) -> None:
    """Write one length-prefixed pickle to a binary stream and flush it."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    fh.write(_LEN.pack(len(data)) + data)
    fh.flush()


def read_message(fh) -> Any:
    """Read one message written by :func:`write_message`; EOFError at the end."""
    head = fh.read(_LEN.size)
    if len(head) < _LEN.size:
        raise EOFError("the other side closed the pipe")
    n = _LEN.unpack(head)[0]
    data = fh.read(n)
    if len(data) < n:
        raise EOFError("the other side closed the pipe")
    return pickle.loads(data)  # noqa: S301 - our own child process, over its own pipes


class DofWorker:
    """A child process running :func:`origami.gui.derived.dof_run` on request.

    :meth:`run` is thread-safe (one count at a time); :attr:`ready` is set once the child
    has imported the counting code.
    """

    def __init__(self):
        self.proc = subprocess.Popen([sys.executable, "-m", "origami.gui.dof_worker"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.ready = threading.Event()
        self._lock = threading.Lock()
        self._lock.acquire()
        threading.Thread(target=self._wait_ready, daemon=True).start()

    def _wait_ready(self) -> None:
        try:
            if read_message(self.proc.stdout) == "ready":
                self.ready.set()
        except (EOFError, OSError, pickle.UnpicklingError):
            pass
        finally:
            self._lock.release()

    def run(self, prepared: tuple) -> dict[str, Any]:
        """The count of ``prepared``; raises what the count raised, or OSError/EOFError when
        the worker is gone."""
        with self._lock:
            if not self.ready.is_set() or self.proc.poll() is not None:
                raise OSError("the DOF worker process is not running")
            write_message(self.proc.stdin, prepared)
            tag, value = read_message(self.proc.stdout)
        if tag == "error":
            raise value
        return value

    def close(self) -> None:
        """End the worker (closing its stdin ends it; terminate if it does not)."""
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.terminate()


def main() -> None:
    """The worker's loop: read a prepared count, answer ``("ok", result)`` or
    ``("error", exception)``, until stdin closes."""
    inp, out = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # anything printed must not corrupt the answers
    try:
        os.nice(DOF_NICE)
    except (AttributeError, OSError):  # no nice values on this OS: count at equal priority
        pass
    from origami.gui.derived import dof_run

    try:
        write_message(out, "ready")
        while True:
            try:
                prepared = read_message(inp)
            except EOFError:
                return
            try:
                answer = ("ok", dof_run(*prepared))
            except Exception as exc:  # noqa: BLE001 - sent back and raised in the server
                answer = ("error", exc)
            write_message(out, answer)
    except BrokenPipeError:  # the server ended first (e.g. while this worker started)
        return


if __name__ == "__main__":
    main()
