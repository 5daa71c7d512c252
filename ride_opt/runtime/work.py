"""The units of work of a stage on a :class:`~ride_opt.runtime.progress.Progress`: named units with expected
costs (:class:`StageWork`), and the share done of a batch run on a pool of workers (:class:`BatchEstimate`)."""
from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, TextIO

from tqdm import tqdm  # type: ignore[import-untyped]

if TYPE_CHECKING:
    from ride_opt.runtime.progress import Progress


def hms(s: float) -> str:
    """Seconds ``s`` as ``m:ss`` (``h:mm:ss`` from an hour); returns the text."""
    s = int(round(max(s, 0.0)))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:d}:{s % 60:02d}"


def stream_mode(stream: TextIO, enabled: bool = True) -> str:
    """Returns ``"quiet"`` if not ``enabled``, else ``"tty"`` for a terminal ``stream`` and ``"log"`` otherwise."""
    return "quiet" if not enabled else "tty" if getattr(stream, "isatty", lambda: False)() else "log"


def _every(poll: float, fn: Callable[[], object]) -> threading.Event:
    """Call ``fn`` every ``poll`` s from a daemon thread; returns the event that stops it."""
    stop = threading.Event()

    def run() -> None:
        while not stop.wait(poll):
            fn()

    threading.Thread(target=run, daemon=True, name="progress-heartbeat").start()
    return stop


class BatchEstimate:
    """The share of a batch done, for units handed out in order to ``workers`` processes.

    A unit counts fully when it completes; one in flight (started, as the executors do, when a worker
    frees) counts by the time it has run at the speed measured on the completed units (at most 90 % of
    its cost), so that a few long units in flight neither stall the ETA nor make it jump.

    Parameters
    ----------
    costs : sequence of float
        Expected cost of each unit, in the order they are handed out.
    workers : int
        Number of worker processes.
    clock : callable, optional
        Seconds (default ``time.perf_counter``).
    """

    def __init__(self, costs: Sequence[float], workers: int, clock: Callable[[], float] | None = None) -> None:
        self.clock = clock or time.perf_counter
        self.costs = [float(c) for c in costs]
        self.total = sum(self.costs) or 1e-12
        self.workers = max(1, min(int(workers), len(self.costs) or 1))
        self.begun = {k: self.clock() for k in range(min(self.workers, len(self.costs)))}
        self.next, self.done_cost, self.done_wall = len(self.begun), 0.0, 0.0
        self.completed: set[int] = set()

    def complete(self, k: int) -> float:
        """Unit ``k`` (its position in ``costs``) completed; returns the share of the batch done."""
        now = self.clock()
        if k not in self.completed:
            self.completed.add(k)
            self.done_cost += self.costs[k]
            self.done_wall += now - self.begun.pop(k, now)
        if self.next < len(self.costs):
            self.begun[self.next], self.next = now, self.next + 1
        rate = self.done_wall / self.done_cost if self.done_cost > 0 and self.done_wall > 0 else None
        flying = sum(min((now - t) / rate, 0.9 * self.costs[j]) for j, t in self.begun.items()) if rate else 0.0
        return min((self.done_cost + flying) / self.total, 1.0)


class StageWork:
    """The units of work of a stage (or of a part of one) on a progress reporter, advanced as they finish.

    Parameters
    ----------
    progress : Progress, a reporter with ``to(fraction)``, or None
        A :class:`~ride_opt.runtime.progress.Progress` gets the units as its current stage's work; a
        reporter (:meth:`part` of an outer ``StageWork``) is moved to the share of the units done.
    units : sequence of (label, cost)
        In order; ``cost`` in expected seconds (:mod:`ride_opt.study.costs`).
    """

    def __init__(self, progress: Any, units: Sequence[tuple[str, float]]) -> None:
        from ride_opt.runtime.progress import Progress

        self.progress, self.units = progress, list(units)
        self.cost = dict(self.units)
        self.total = sum(c for _, c in self.units) or 1e-12
        self.advanced: dict[str, float] = {}           # label -> cost already reported for it
        self.whole = isinstance(progress, Progress)
        if self.whole:
            progress.work(self.total, None, label=self.units[0][0] if self.units else "")

    def _move(self, label: str, cost: float, units: int, shown: str) -> None:
        if cost <= 0 and not units and shown == label:
            return
        self.advanced[label] = self.advanced.get(label, 0.0) + cost
        if self.progress is not None and self.whole:
            self.progress.advance(cost, units, label=shown)
        elif self.progress is not None:
            self.progress.to(sum(self.advanced.values()) / self.total, label=shown)

    def done(self, label: str) -> None:
        """Unit ``label`` has finished (the line then names the next unit)."""
        names = [n for n, _ in self.units]
        k = names.index(label) + 1 if label in names else len(names)
        self._move(label, max(self.cost[label] - self.advanced.get(label, 0.0), 0.0), 1,
                   names[k] if k < len(names) else label)

    def within(self, label: str, fraction: float, shown: str | None = None) -> None:
        """Unit ``label`` is ``fraction`` done (``shown``: the text of the progress line, default ``label``)."""
        target = self.cost[label] * min(max(float(fraction), 0.0), 1.0)
        self._move(label, max(target - self.advanced.get(label, 0.0), 0.0), 0, shown or label)

    def part(self, label: str) -> _UnitReporter | None:
        """Returns a ``start``/``bar``/``to`` reporter inside unit ``label`` (None without progress)."""
        return None if self.progress is None else _UnitReporter(self, label)


class _UnitReporter:
    """Progress inside one :class:`StageWork` unit, for library code that reports with ``start``/``bar``/``to``."""

    def __init__(self, work: StageWork, label: str) -> None:
        self._stage, self.label = work, label
        self.enabled = getattr(work.progress, "enabled", True)

    def start(self, name: str, cost: float | None = None) -> None:
        """Library code naming its work: the unit keeps its own label."""

    def done(self, name: str | None = None, extra: str = "") -> None:
        """Library code closing its work: the unit is closed by its stage."""

    def bar(self, label: str, k: int, n: int) -> None:
        """``k`` of ``n`` sub-units are done."""
        self._stage.within(self.label, k / max(int(n), 1), f"{self.label} {k}/{n}")

    def to(self, fraction: float, label: str | None = None) -> None:
        """The unit is ``fraction`` done."""
        self._stage.within(self.label, fraction, label)


class _Ticker:
    """:meth:`Progress.ticker`: a thread printing the elapsed time and the ETA of one piece of work."""

    def __init__(self, progress: Progress, name: str, expected_s: float) -> None:
        self.p, self.name, self.expected, self.shown = progress, name, expected_s, False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def line(self) -> str:
        """Returns the ticker's line: elapsed, ETA and the expected time at the measured speed."""
        el, exp = self.p.clock() - self.t0, self.expected * self.p.speed_factor()
        eta = f"ETA ~{hms(exp - el)}" if exp > el else "longer than expected"
        return f"    {self.name}: elapsed {hms(el)}, {eta} (expected {hms(exp)})"

    def _run(self) -> None:
        tty = self.p.mode == "tty"
        interval = 0.25 if tty else self.p.log_interval_s
        next_t = self.t0 + (self.p.min_s if tty else max(self.p.min_s, interval))
        while not self._stop.wait(0.05 if tty else min(0.5, interval / 4)):
            if self.p.clock() >= next_t:
                self.shown, next_t = True, self.p.clock() + interval
                if tty:
                    self.p._live = live = self.p._live or tqdm.status_printer(self.p.stream)
                    live(self.line())
                else:
                    self.p.stream.write(self.line() + "\n")
                    self.p.stream.flush()

    def __enter__(self) -> _Ticker:
        self.t0 = self.p.clock()
        if self.p.enabled:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            if self.shown:
                self.p._print(f"    {self.name}: done in {self.p.clock() - self.t0:.1f} s")


class SweepLines:
    """A sweep's reporter (``update(point, row)``): a line per completed point with a cost-weighted ETA.

    Parameters
    ----------
    progress : Progress
        Its stream, mode and clock.
    total, skipped, workers : int
        Points to evaluate, points found done, worker processes (for the first line).
    cost : callable or None
        Expected cost of a point (weighs the ETA); None counts points.
    pending : list
        The points to evaluate.
    """

    def __init__(self, progress: Progress, total: int, skipped: int, workers: int,
                 cost: Callable[[Any], float] | None, pending: list[Any]) -> None:
        self.p, self.total, self.done_points, self.failed, self._cost = progress, total, 0, 0, cost
        self.enabled, self.clock, self.t0 = progress.enabled, progress.clock, progress.clock()
        self.total_cost, self.done_cost = (sum(cost(p) for p in pending) if cost is not None else None), 0.0
        progress._print(f"sweep: {total} points to evaluate on {workers} worker{'s' if workers != 1 else ''}"
                    + (f", {skipped} already done (skipped)" if skipped else ""))

    def update(self, point: Any, row: dict[str, Any]) -> None:
        """Print one line for the completed sweep ``point`` (``row``: its result row)."""
        self.done_points += 1
        ok = row["status"] == "ok"
        self.failed += not ok
        el = self.clock() - self.t0
        if self.total_cost and self._cost is not None:
            self.done_cost += self._cost(point)
            eta = el / max(self.done_cost, 1e-9) * max(self.total_cost - self.done_cost, 0.0)
        else:
            eta = el / self.done_points * (self.total - self.done_points)
        self.p._print(f"[{self.done_points:{len(str(self.total))}d}/{self.total}] {'ok    ' if ok else 'FAILED'} "
                    f"{point.label():42s} {row['wall_s']:6.2f} s | elapsed {hms(el)}, ETA {hms(eta)}"
                    + ("" if ok else f"  ({row['error']})"))
