"""The one progress reporter of long runs (the study's stages and batches, a sweep's points), on stderr."""

import sys
import time


def hms(s):
    """Seconds as ``m:ss`` (or ``h:mm:ss`` from an hour)."""
    s = int(round(s))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:d}:{s % 60:02d}"


class Progress:
    """Stage lines with elapsed time, a bar for batches, and one line per completed sweep point.

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stderr``.
    enabled : bool
        False prints nothing (the counters are still kept).

    Notes
    -----
    * :meth:`start` / :meth:`done` -- one line per stage of a study;
    * :meth:`bar` -- a progress bar of a batch (on a terminal; a line per quarter on a log file);
    * :meth:`points` then :meth:`update` -- a sweep: a header, then a line per point with its
      status, wall time, elapsed time and the ETA (weighted by the points' expected cost when
      a ``cost`` function is given).
    """

    def __init__(self, stream=None, enabled=True):
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.stage_t0 = self.t0
        self.total = self.done_points = self.failed = 0
        self.total_cost = None
        self.done_cost = 0.0
        self._cost = None
        self._fmt = "[{}]"

    # ---------------------------------------------------------------- stages and batches
    def elapsed(self):
        return time.perf_counter() - self.t0

    def start(self, name):
        self.stage_t0 = time.perf_counter()
        self._print(f"[{self.elapsed():7.1f} s] {name} ...")

    def done(self, name, extra=""):
        dt = time.perf_counter() - self.stage_t0
        self._print(f"[{self.elapsed():7.1f} s] {name} done in {dt:.1f} s {extra}".rstrip())

    def bar(self, label, k, n):
        """A progress bar on a terminal; on a log file, a line at every quarter (with the ETA)."""
        if not self.enabled:
            return
        width = 30
        fill = int(width * k / max(n, 1))
        elapsed = time.perf_counter() - self.stage_t0
        eta = elapsed / max(k, 1) * (n - k)
        text = f"    {label} [{'#' * fill}{'.' * (width - fill)}] {k}/{n}, ETA {eta:.0f} s"
        if getattr(self.stream, "isatty", lambda: False)():
            self.stream.write("\r" + text + ("\n" if k >= n else ""))
        elif k == n or k * 4 // max(n, 1) != (k - 1) * 4 // max(n, 1):
            self.stream.write(text + "\n")
        self.stream.flush()

    # ---------------------------------------------------------------- sweep points
    def points(self, total, skipped=0, workers=1, cost=None, pending=()):
        """Begin a sweep of ``total`` points (``skipped`` found done); ``cost(point)`` weighs the ETA."""
        self.total, self.done_points, self.failed = int(total), 0, 0
        self._cost = cost
        self.total_cost = sum(cost(p) for p in pending) if cost is not None else None
        self.done_cost = 0.0
        self.t0 = time.perf_counter()
        self._fmt = f"[{{:{len(str(total))}d}}/{total}]"
        self._print(f"sweep: {total} points to evaluate on {workers} worker{'s' if workers != 1 else ''}"
                    + (f", {skipped} already done (skipped)" if skipped else ""))
        return self

    def update(self, point, row):
        """One line for a completed point (``row``: its result row)."""
        self.done_points += 1
        self.failed += row["status"] != "ok"
        elapsed = time.perf_counter() - self.t0
        if self.total_cost:  # weigh the remaining points by their expected cost
            self.done_cost += self._cost(point)
            eta = elapsed / max(self.done_cost, 1e-9) * max(self.total_cost - self.done_cost, 0.0)
        else:
            eta = elapsed / self.done_points * (self.total - self.done_points)
        status = "ok    " if row["status"] == "ok" else "FAILED"
        extra = "" if row["status"] == "ok" else f"  ({row['error']})"
        self._print(f"{self._fmt.format(self.done_points)} {status} {point.label():42s} {row['wall_s']:6.2f} s | "
                    f"elapsed {hms(elapsed)}, ETA {hms(eta)}{extra}")

    def _print(self, text):
        if self.enabled:
            print(text, file=self.stream, flush=True)
