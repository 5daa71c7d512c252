"""One sweep run per output directory: an advisory lock on ``DIR/.lock``.

Two runs appending to one ``results.jsonl`` would both evaluate every point and race
on the tables.  :class:`DirectoryLock` takes ``fcntl.flock(LOCK_EX)`` on ``DIR/.lock``
for the whole run and writes the holder into it (PID, host, start time, command line),
so the second run can say who holds the directory.  The kernel releases a ``flock``
when its holder dies, however it dies, so a lock left by a killed run is never stale:
the next run simply takes it (and says that the previous holder ended without
releasing it).  The lock file's descriptor is not inherited by the worker processes
(``O_CLOEXEC``), so an orphaned worker could not keep the directory locked either.
"""

from __future__ import annotations

import json
import os
import socket
import sys
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from ride_opt.errors import RideOptError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]


class DirectoryLocked(RideOptError):
    """The output directory is being written by another sweep run."""


class DirectoryLock:
    """Exclusive lock of a sweep output directory (a context manager).

    Parameters
    ----------
    out_dir : str or Path
        The directory (must exist).

    Attributes
    ----------
    path : Path
        ``out_dir / ".lock"``.
    previous : dict or None
        The record of an earlier holder that ended without releasing the lock (it was
        killed), found when the lock was taken.
    """

    FILENAME = ".lock"

    def __init__(self, out_dir):
        self.path = Path(out_dir) / self.FILENAME
        self.previous = None
        self._fd = None

    def acquire(self, wait: bool = False, on_wait: Callable[..., Any] | None = None) -> DirectoryLock:
        """Take the lock; raise :class:`DirectoryLocked` naming the holder, or block if ``wait``.

        ``on_wait`` is called once with a message naming the holder before blocking.
        """
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            if fcntl is not None:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    holder = describe(_read(fd))
                    if not wait:
                        raise DirectoryLocked(f"output directory {self.path.parent} is in use by another sweep run "
                                              f"({holder}); wait for it to finish, or rerun with --wait") from None
                    if on_wait is not None:
                        on_wait(f"output directory {self.path.parent} is in use by another sweep run ({holder}); "
                                "waiting for it to finish")
                    fcntl.flock(fd, fcntl.LOCK_EX)  # interruptible: Ctrl-C / SIGTERM still end the wait
            self.previous = _read(fd) or None  # a record left behind: its holder died holding the lock
            record = {"pid": os.getpid(), "host": socket.gethostname(),
                      "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                      "argv": sys.argv}
            data = json.dumps(record).encode()
            os.ftruncate(fd, 0)
            os.pwrite(fd, data, 0)
            os.fsync(fd)
        except BaseException:
            os.close(fd)
            raise
        self._fd = fd
        return self

    def release(self) -> None:
        """Empty the record (a clean end) and release the lock."""
        if self._fd is None:
            return
        try:
            os.ftruncate(self._fd, 0)
            if fcntl is not None:
                fcntl.flock(self._fd, fcntl.LOCK_UN)
        finally:
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()
        return False


def _read(fd):
    """The holder record in the lock file ({} if empty or unreadable)."""
    try:
        size = os.fstat(fd).st_size
        text = os.pread(fd, min(size, 65536), 0).decode("utf-8", "replace") if size else ""
        rec = json.loads(text) if text.strip() else {}
    except (OSError, ValueError):
        return {}
    return rec if isinstance(rec, dict) else {}


def describe(record: Any) -> str:
    """``PID 1234 on host, started 2025-01-01T12:00:00+00:00`` (or what of it is known)."""
    if not record:
        return "PID unknown: its lock record is not written yet"
    host = f" on {record['host']}" if record.get("host") else ""
    return f"PID {record.get('pid', '?')}{host}, started {record.get('started_utc', '?')}"
