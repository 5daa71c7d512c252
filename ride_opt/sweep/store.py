"""The append-only row store of a sweep directory (``results.jsonl``) and its checks.

Every row is one line of strict JSON written by a single ``write`` (``O_APPEND``, then
``fsync``) with SIGINT/SIGTERM held off, so a run that dies leaves at most a torn
*last* line.  Before a run appends anything, :meth:`ResultStore.repair` moves a torn
tail and every unusable line (not UTF-8, not strict JSON, not an object, a non-string
key, missing fields, an unknown status, a non-finite wall time) to
``results.jsonl.rejected`` and rewrites the store atomically without them, returning
one warning per line naming the file and the line; the points those lines held are
then evaluated again.  :func:`strict_row` turns a result into what strict JSON can
hold: non-finite values become null with the reason, and a non-finite metric makes the
row a counted failure.
"""

from __future__ import annotations

import json
import math
import os
import signal
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ride_opt.sweep.preview import PREVIEW_AXES
from ride_opt.sweep.results import AXIS_COLUMNS, _json_default, finite_or_none

#: columns every stored row must have (the axes of its point, its status and wall time); the preview
#: columns only when set (rows of stores written before the preview axes stay usable: their points have none)
REQUIRED_COLUMNS = tuple(c for c in AXIS_COLUMNS if c != "index" and c not in PREVIEW_AXES) + ("status", "wall_s")
STATUSES = ("ok", "failed")
_HELD = {signal.SIGINT, signal.SIGTERM}


def _reject_constant(name):
    raise ValueError(f"non-finite number {name} (not strict JSON)")


def is_finite_number(v: float) -> bool:
    """True for an int or float (not a bool) that is finite."""
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def parse_row(raw: bytes) -> tuple[dict[str, float | str] | None, str | None]:
    """Parse and check one stored line (bytes); returns ``(row, None)`` or ``(None, reason)``.

    A row is usable when it is strict JSON (no ``NaN``/``Infinity``), an object with a
    string ``key``, a ``status`` of "ok" or "failed", every column of
    :data:`REQUIRED_COLUMNS` and a finite number for ``wall_s``.
    """
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        return None, f"not UTF-8 text (byte {exc.start}: binary data?)"
    try:
        row = json.loads(text, parse_constant=_reject_constant)
    except ValueError as exc:  # json.JSONDecodeError is a ValueError
        return None, f"not a JSON row ({str(exc).splitlines()[0][:80]})"
    if not isinstance(row, dict):
        return None, f"a JSON {type(row).__name__}, not an object"
    if not isinstance(row.get("key"), str) or not row["key"]:
        return None, f"key is {type(row.get('key')).__name__ if 'key' in row else 'missing'}, not a string"
    if any(c not in row for c in REQUIRED_COLUMNS):
        return None, "missing field(s) " + ", ".join(c for c in REQUIRED_COLUMNS if c not in row)
    if row["status"] not in STATUSES:
        return None, f"status {row['status']!r} is not one of {', '.join(STATUSES)}"
    if not is_finite_number(row["wall_s"]) and not (row["wall_s"] is None and row["status"] == "failed"):
        return None, f"wall_s = {row['wall_s']!r} is not a finite number"
    return row, None


def strict_row(row: Mapping[Any, Any], metrics: tuple[Any, ...]) -> dict[Any, Any]:
    """A copy of a result row that strict JSON can hold, with every undefined value explained.

    Non-finite floats become None; ``row["undefined"]`` names each with its value.  A
    non-finite *metric* (or wall time) of an "ok" row makes the row "failed" with that
    reason: a diverged or undefined result is counted as a failure, never averaged as a gap.
    """
    plain = json.loads(json.dumps(row, default=_json_default))  # numpy -> Python; NaN/inf survive as floats
    undefined = {}
    for k, v in list(plain.items()):
        if isinstance(v, float) and not math.isfinite(v):
            undefined[k] = repr(v)
            plain[k] = None
        elif isinstance(v, (dict, list)):
            clean = finite_or_none(v)
            if clean != v:
                undefined[k] = "contains non-finite numbers (set to null)"
                plain[k] = clean
    if undefined:
        plain["undefined"] = undefined
        bad = [m for m in tuple(metrics) + ("wall_s",) if m in undefined]
        if bad and plain.get("status") == "ok":
            plain["status"] = "failed"
            plain["error"] = "non-finite result " + ", ".join(f"{m} = {undefined[m]}" for m in bad)
    return plain


class ResultStore:
    """The append-only row store of a sweep directory (``results.jsonl``).

    Each row is one line written by a single ``os.write`` of the line and its newline
    to a file opened with ``O_APPEND``, then ``fsync``: a crash leaves at most one torn
    *last* line, which :meth:`repair` removes before anything is appended.

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if needed).

    Attributes
    ----------
    line_of : dict
        Point key -> line number of the row :meth:`load` returned for it.
    """

    FILENAME = "results.jsonl"
    REJECTED = "results.jsonl.rejected"
    #: unusable lines reported one by one (a binary file would give one per "line")
    MAX_WARNINGS = 5

    def __init__(self, out_dir):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.path = self.dir / self.FILENAME
        self.line_of = {}

    def _read(self):
        return self.path.read_bytes() if self.path.exists() else b""

    def _scan(self, data):
        """``(rows, good_lines, bad)``: bad is a list of (line number, byte offset, raw, reason)."""
        rows, lines, bad = OrderedDict(), [], []
        self.line_of = {}
        offset = 0
        parts = data.split(b"\n")
        for n, raw in enumerate(parts, start=1):
            start, offset = offset, offset + len(raw) + 1
            last = n == len(parts)
            if not raw.strip():
                continue
            row, reason = parse_row(raw)
            if row is None:
                if last:  # no newline after it: the write was cut short
                    reason = f"torn last line at byte offset {start} ({len(raw)} bytes, no newline): {reason}"
                bad.append((n, start, raw, reason))
                continue
            rows[row["key"]] = row
            self.line_of[row["key"]] = n
            lines.append(raw)
        return rows, lines, bad

    def load(self) -> Any:
        """Rows by point key (the last usable row of a key wins; unusable lines are left out)."""
        return self._scan(self._read())[0]

    def repair(self) -> list[Any]:
        """Make the store hold only usable, complete lines (call with the directory locked, before appending).

        A torn last line (no newline: the writer died) and every unusable line are moved
        to ``results.jsonl.rejected`` (as JSON records with the line number and reason)
        and the store is rewritten atomically without them; a complete last row that
        only lacks its newline gets one.  The points those lines held are then absent,
        so the sweep evaluates them again.

        Returns
        -------
        list of str
            One warning per line removed (up to :attr:`MAX_WARNINGS`, then one for the
            rest), naming the file and the line (and the byte offset of a torn tail).
        """
        data = self._read()
        if not data:
            return []
        _, lines, bad = self._scan(data)
        if not bad and data.endswith(b"\n"):
            return []
        warnings = []
        if bad:
            recs = [{"line": n, "byte_offset": off, "reason": reason, "text": raw.decode("utf-8", "replace")}
                    for n, off, raw, reason in bad]
            _durable_write(self.dir / self.REJECTED, "".join(json.dumps(r) + "\n" for r in recs).encode(), "ab")
            for n, _, _, reason in bad[:self.MAX_WARNINGS]:
                warnings.append(f"{self.path} line {n}: {reason}; skipped (moved to {self.REJECTED}), "
                                "the point it held is evaluated again")
            if len(bad) > self.MAX_WARNINGS:
                warnings.append(f"{self.path}: {len(bad) - self.MAX_WARNINGS} more unusable lines (lines "
                                f"{bad[self.MAX_WARNINGS][0]}-{bad[-1][0]}) skipped the same way; see {self.REJECTED}")
        tmp = self.path.with_suffix(".jsonl.tmp")
        _durable_write(tmp, b"".join(raw + b"\n" for raw in lines), "wb")
        os.replace(tmp, self.path)
        _fsync_dir(self.dir)
        self.load()
        return warnings

    def append(self, row: Mapping[Any, Any]) -> None:
        """Append one row (strict JSON) with a single ``write`` and make it durable before returning.

        SIGINT and SIGTERM are held off while the line is written, so an interrupt
        cannot cut a row short (their handlers run right after).
        """
        data = (json.dumps(row, default=_json_default, allow_nan=False) + "\n").encode("utf-8")
        held = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD) if hasattr(signal, "pthread_sigmask") else None
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
            try:
                view = memoryview(data)
                while view:  # a regular file takes it in one write; loop for the rare short write
                    view = view[os.write(fd, view):]
                os.fsync(fd)
            finally:
                os.close(fd)
        finally:
            if held is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, held)


def _durable_write(path, data, mode):
    with open(path, mode) as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def _fsync_dir(path):
    """Make a rename in ``path`` durable (POSIX)."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
