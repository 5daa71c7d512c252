"""Progress of long runs on stderr, a thin adapter over :mod:`tqdm` with a cost-weighted stage and run ETA.

A stage's line is a tqdm meter in *expected cost* (reference-machine s, :mod:`ride_opt.study.costs`) advanced by
each finished unit's cost; its ETA is ``(total - n) / rate`` at the speed measured on the stage (before its first
unit, on the earlier stages, which also scales the planned rest of the run: :meth:`Progress.plan`).  Modes: ``tty``
(one line rewritten by tqdm), ``log`` (CI: a line per quarter or ``log_interval_s``), ``quiet`` (``--json``).
"""
from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from typing import Any, TextIO

from tqdm import tqdm  # type: ignore[import-untyped]

from ride_opt.runtime.work import BatchEstimate, StageWork, _every, _Ticker, hms, stream_mode

MODES = ("tty", "log", "quiet")
PRIOR_S = 5.0  #: seconds of work at the expected speed that the measured speed factor starts from
BAR = "    {desc} [{bar:24}]{count} {percentage:3.0f} %, elapsed {el}, ETA {eta}{run}"


class Progress:
    """Stage lines and units of work with a cost-weighted stage ETA and the run ETA, drawn by tqdm.

    Parameters
    ----------
    stream, enabled, mode, clock : file, bool, {"tty", "log", "quiet"}, callable, optional
        Default ``sys.stderr``; False is the quiet mode; default mode from both (:func:`stream_mode`);
        seconds (default ``time.perf_counter``; tests give a fake clock).
    log_interval_s, min_s : float
        A log line at least every ``log_interval_s``; no line for work younger than ``min_s``.
    trace, heartbeat : list, bool, optional
        Gets a dict per stage start/end and advance (``benchmarks/bench_progress_eta.py`` reads it);
        a thread refreshing the line during a long unit (default: on with the real clock).
    """

    def __init__(self, stream: TextIO | None = None, enabled: bool = True, mode: str | None = None,
                 clock: Callable[[], float] | None = None, log_interval_s: float = 30.0, min_s: float = 3.0,
                 trace: list[dict[str, Any]] | None = None, heartbeat: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        self.mode = mode or stream_mode(self.stream, enabled)
        if self.mode not in MODES:
            raise ValueError(f"Progress mode {self.mode!r}: one of {', '.join(MODES)}")
        self.enabled, self.clock = self.mode != "quiet", clock or time.perf_counter
        self.log_interval_s, self.min_s, self.trace = float(log_interval_s), float(min_s), trace
        self.heartbeat = (clock is None) if heartbeat is None else bool(heartbeat)
        self._lock = threading.RLock()
        self._beat: threading.Event | None = None
        self._live: Callable[[str], None] | None = None
        self.t0 = self.stage_t0 = self.work_t0 = self._last_line = self.clock()
        self.stage: str | None = None
        self.total_cost: float | None = None
        self.planned: dict[str, float] = {}
        self.finished: dict[str, tuple[float, float]] = {}   # stage -> (expected cost done, wall s)
        self.done_cost, self.units_total, self.units_done, self.label, self._quarter = 0.0, 0, 0, "", 0

    def elapsed(self) -> float:
        """Returns the seconds since the reporter started."""
        return self.clock() - self.t0

    def plan(self, costs: dict[str, float]) -> Progress:
        """Set the expected cost (s) of each stage of the run, ``{stage: cost}``; returns self."""
        self.planned = {str(k): max(float(v), 0.0) for k, v in costs.items()}
        return self

    def _event(self, event: str, **kw: Any) -> None:
        if self.trace is not None:
            self.trace.append({"event": event, "t": self.clock() - self.t0, "stage": self.stage, **kw})

    def start(self, name: str, cost: float | None = None) -> None:
        """Stage ``name`` begins (``cost``: its expected s if not planned); prints its line."""
        self.stage, self.stage_t0 = name, self.clock()
        if cost is not None:
            self.planned[name] = max(float(cost), 0.0)
        self.work_t0 = self._last_line = self.stage_t0
        self.total_cost, self.done_cost, self.units_total, self.units_done, self.label = None, 0.0, 0, 0, ""
        self._event("start", run_eta_s=self.overall_eta() if self.planned else None)
        exp = self.planned.get(name)
        tail = "" if exp is None else f" (expected {hms(exp * self.speed_factor())}" + (
            f", run ETA {hms(self.overall_eta())})" if len(self.planned) > 1 else ")")
        self._print(f"[{self.elapsed():7.1f} s] {name} ...{tail}")
        self._stop_beat()
        if self.enabled and self.heartbeat:
            self._beat = _every(min(0.5, (1.0 if self.mode == "tty" else self.log_interval_s) / 4),
                                lambda: self._report(beat=True))

    def _stop_beat(self) -> None:
        if self._beat is not None:
            self._beat.set()
        self._beat = None

    def done(self, name: str, extra: str = "") -> None:
        """Stage ``name`` ended (``extra``: text for its line); its measured speed calibrates the ETA."""
        self._stop_beat()
        dt = self.clock() - self.stage_t0
        expected = self.done_cost if self.total_cost else self.planned.get(name)
        if expected or name in self.planned:
            self.finished[name] = (expected, dt) if expected else (0.0, 0.0)
        self._event("done", wall_s=dt)
        self.stage, self.total_cost = None, None
        self._print(f"[{self.elapsed():7.1f} s] {name} done in {dt:.1f} s {extra}".rstrip())

    def work(self, total_cost: float, units: int | None = None, label: str = "units") -> Progress:
        """Declare the current stage's work: ``total_cost`` (expected s) in ``units`` units; returns self."""
        self.total_cost, self.done_cost, self.work_t0 = max(float(total_cost), 1e-12), 0.0, self.clock()
        self.units_total, self.units_done, self.label, self._quarter = int(units or 0), 0, label, 0
        if self.stage is not None and self.stage not in self.planned:
            self.planned[self.stage] = self.total_cost
        return self

    def advance(self, cost: float = 1.0, units: int = 1, label: str | None = None) -> None:
        """``units`` units of expected ``cost`` (s) are done (``label``: new text of the line)."""
        total = self.total_cost if self.total_cost is not None else self.work(cost, units).total_cost or 0.0
        self.done_cost = min(self.done_cost + max(float(cost), 0.0), total)
        self.units_done, self.label = self.units_done + int(units), label or self.label
        self._report()

    def fraction(self) -> float:
        """Returns the share of the current stage's expected cost done (0 without declared work)."""
        return min(self.done_cost / self.total_cost, 1.0) if self.total_cost else 0.0

    def speed_factor(self, current: bool = True) -> float:
        """Returns wall / expected cost measured on the finished stages (and this one's if ``current``)."""
        exp = PRIOR_S + sum(e for e, _ in self.finished.values())
        wall = PRIOR_S + sum(w for _, w in self.finished.values())
        if current and self.total_cost and self.done_cost > 0:
            exp, wall = exp + self.done_cost, wall + self.clock() - self.work_t0
        return wall / exp

    def stage_eta(self) -> float | None:
        """Returns the seconds left in this stage, ``wall / cost done x cost left`` (None without declared work)."""
        if self.total_cost is None:
            return None
        left, wall = max(self.total_cost - self.done_cost, 0.0), self.clock() - self.work_t0
        if self.done_cost > 0:
            return wall / self.done_cost * left
        return max(left * self.speed_factor(current=False) - wall, 0.0)

    def overall_eta(self) -> float:
        """Returns the seconds left in the planned run: this stage's ETA plus the stages still to run."""
        f = self.speed_factor()
        rest = f * sum(c for s, c in self.planned.items() if s not in self.finished and s != self.stage)
        eta = self.stage_eta() if self.stage is not None else 0.0
        return rest + (max(self.planned.get(self.stage or "", 0.0) * f - self.clock() + self.stage_t0, 0.0)
                       if eta is None else eta)

    def bar(self, label: str, k: int, n: int) -> None:
        """``k`` of ``n`` equal units ``label`` are done (a new label or count starts a new batch)."""
        n = max(int(n), 1)
        if self.total_cost is None or self.label != label or self.units_total != n or k < self.units_done:
            self.work(float(n), n, label)
        self.advance((self.total_cost or float(n)) / n * (k - self.units_done), k - self.units_done)

    def ticker(self, name: str, expected_s: float) -> _Ticker:
        """Returns a context manager showing elapsed time and ``expected x speed - elapsed`` of one piece of work."""
        return _Ticker(self, name, float(expected_s))

    def status_line(self) -> str:
        """Returns the current stage's line: a ``tqdm.format_meter`` of the cost done, with the ETAs."""
        eta, total = self.stage_eta(), self.total_cost or 1e-12
        run = f" (run ETA {hms(self.overall_eta())})" if len(self.planned) > 1 and self.stage in self.planned else ""
        return str(tqdm.format_meter(min(self.done_cost, total), total, 0.0, ascii=".#", bar_format=BAR, run=run,
                                 prefix=f"{self.stage or ''}{': ' if self.stage and self.label else ''}{self.label}",
                                 count=f" {self.units_done}/{self.units_total}" if self.units_total else "",
                                 el=hms(self.clock() - self.stage_t0), eta="?" if eta is None else hms(eta)))

    def _report(self, beat: bool = False) -> None:
        with self._lock:
            now = self.clock()
            if not beat:
                self._event("advance", label=self.label, fraction=self.fraction(), stage_eta_s=self.stage_eta(),
                            run_eta_s=self.overall_eta() if self.planned else None)
            if not self.enabled or self.total_cost is None or now - self.work_t0 < self.min_s:
                return
            since, quarter = now - self._last_line, int(4 * self.fraction() + 1e-9)
            tty = self.mode == "tty"
            if tty and (since >= 1.0 if beat else (self.fraction() >= 1.0 or since >= 0.25)):
                self._live = live = self._live or tqdm.status_printer(self.stream)
                live(self.status_line())
                self._last_line = now
            elif not tty and ((quarter > self._quarter and not beat) or since >= self.log_interval_s):
                self._quarter, self._last_line = max(quarter, self._quarter), now
                self.stream.write(self.status_line() + "\n")
                self.stream.flush()

    def finish(self, text: str) -> None:
        """Print the one final summary line ``text`` (in every mode, quiet included)."""
        self._stop_beat()
        self._print(text, always=True)

    def _print(self, text: str, always: bool = False) -> None:
        if self.enabled or always:
            with self._lock:
                print(("\n" if self._live else "") + text, file=self.stream, flush=True)
                self._live = None

__all__ = ["MODES", "BatchEstimate", "Progress", "StageWork", "hms", "stream_mode"]
