"""One generator per output: an advisory lock beside the output file.

The lock is a POSIX record lock (:func:`fcntl.lockf`) on ``.<output name>.lock`` in the
output's folder. The operating system releases it when the process that holds it ends,
however it ends, so a crashed or killed run never leaves it stuck; and a record lock is
the process's own, so the workers a local executor forks do not inherit it. The file
holds who took the lock (process, host, start time, command), for the message a second
generator gets. It is removed when the run ends; one left by a crashed run is taken over
by the next.

Where the file system offers no locks (``fcntl`` missing, or ``ENOLCK`` from a network
file system), generation goes on unlocked, with a warning.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import sys
import warnings
from datetime import datetime, timezone
from pathlib import Path

from .store import StoreError

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None


class OutputLocked(StoreError):
    """Another generator is writing the same output."""


def lock_path(output) -> Path:
    """Where the lock of ``output`` lives."""
    output = Path(output)
    return output.with_name(f".{output.name}.lock")


def _holder(path: Path) -> str:
    try:
        who = json.loads(path.read_text())
        return (f"process {who['pid']} on {who['host']}, since {who['started']} "
                f"({who['command']})")
    except (OSError, ValueError, KeyError, TypeError):
        return "another process (its lock file names no holder)"


class OutputLock:
    """Hold the lock of one output for a ``with`` block.

    Raises
    ------
    OutputLocked
        On entry, if another live process holds it; the message names that process.
    """

    def __init__(self, output):
        self.path = lock_path(output)
        self.output = Path(output)
        self._fd: int | None = None

    def __enter__(self) -> OutputLock:
        if fcntl is None:  # pragma: no cover - Windows
            warnings.warn("no file locks on this platform: two generators on one output "
                          "are not refused", stacklevel=2)
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as err:
                os.close(fd)
                if err.errno in (errno.EACCES, errno.EAGAIN):
                    raise OutputLocked(
                        f"{self.output} is being written by {_holder(self.path)}: wait for "
                        "it to finish (a rerun then resumes or finds it complete), or write "
                        "elsewhere with dataset.output=...") from None
                if err.errno == errno.ENOLCK:
                    warnings.warn(f"{self.path.parent} offers no file locks: two generators "
                                  "on one output are not refused", stacklevel=2)
                    return self
                raise
            # The previous holder may have removed the file between our open and our
            # lock: then we hold a lock on a name nobody else will look at. Start over.
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        self._fd = fd
        who = {"pid": os.getpid(), "host": socket.gethostname(),
               "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
               "command": " ".join(sys.argv)[:200]}
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(who).encode())
        return self

    def __exit__(self, *exc) -> bool:
        if self._fd is not None:
            # Removed while still held, so that a generator waiting to open it cannot
            # lock a file that is about to disappear (it checks the inode, above).
            self.path.unlink(missing_ok=True)
            os.close(self._fd)  # releases the lock
            self._fd = None
        return False
