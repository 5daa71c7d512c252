"""The one progress reporter of long runs (the study's stages and batches, a sweep's points), on stderr.

ETA model
---------
A stage declares its units of work (runs, optimiser starts, configurations) with an
*expected cost* each, in seconds on the reference machine (``ride_opt.study.costs``);
as units complete, the stage's ETA is ``elapsed / done_cost * remaining_cost`` (the
measured speed of this machine on this stage's finished units applied to what is left).
Before any unit finished, the ETA is the remaining expected cost times the speed factor
measured on the stages already done (1 at the start).  The overall ETA of a multi-stage
run (:meth:`Progress.plan`) adds the planned costs of the stages still to run, scaled by
the same speed factor ``measured wall / expected cost`` over the work done so far.

Modes
-----
``"tty"``: one live line rewritten with ``\\r`` (at most every 0.25 s); ``"log"`` (a file,
CI): a line when a stage passes a quarter of its work or every ``log_interval_s`` (30 s),
plus a line per stage start and end; ``"quiet"``: nothing but the final summary line
(:meth:`Progress.finish`).
"""

import sys
import threading
import time

MODES = ("tty", "log", "quiet")
#: weight of the earlier stages' speed in a stage's ETA, as a share of the stage's expected cost
PRIOR_SHARE = 0.03
#: seconds of work at the expected speed the measured speed factor starts from
PRIOR_S = 5.0


def hms(s):
    """Seconds as ``m:ss`` (or ``h:mm:ss`` from an hour)."""
    s = int(round(max(s, 0.0)))
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60:d}:{s % 60:02d}"


def stream_mode(stream, enabled=True):
    """``"quiet"`` when not ``enabled``, else ``"tty"`` for a terminal and ``"log"`` otherwise."""
    if not enabled:
        return "quiet"
    return "tty" if getattr(stream, "isatty", lambda: False)() else "log"


class Progress:
    """Stage lines, units of work with a cost-weighted ETA, an overall ETA, and sweep point lines.

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stderr``.
    enabled : bool
        False is the quiet mode (the counters are still kept; :meth:`finish` still prints).
    mode : {"tty", "log", "quiet"}, optional
        Default from ``enabled`` and ``stream.isatty()`` (:func:`stream_mode`).
    clock : callable, optional
        Seconds (default ``time.perf_counter``; tests give a fake clock).
    log_interval_s : float
        In the log mode, a line at least this often while a stage runs (and at each quarter).
    min_s : float
        No progress line for work that has run less than this (s): short stages stay quiet.
    heartbeat : bool, optional
        A thread that refreshes the line while a long unit runs (every second on a terminal, every
        ``log_interval_s`` on a log); default on with the real clock, off with a fake one.
    trace : list, optional
        Appended on every stage start and end and every advance: ``{"event", "t", "stage",
        "fraction", "stage_eta_s", "run_eta_s"}`` (what the benchmark of the ETA reads).

    Notes
    -----
    * :meth:`plan` -- the expected cost of every stage of a run (overall ETA);
    * :meth:`start` / :meth:`done` -- one line per stage;
    * :meth:`work` then :meth:`advance` -- the units of a stage and their expected costs;
    * :meth:`bar` -- ``k`` of ``n`` equal units (the batch runners' interface);
    * :class:`StageWork` -- named units of a stage; its ``part(label)`` is a reporter for library
      code that reports its own ``start``/``bar`` (e.g. :func:`ride_opt.runtime.executors.map_ordered`);
    * :meth:`ticker` -- one piece of work without units: elapsed time and the cost model's ETA;
    * :meth:`points` then :meth:`update` -- a sweep: a line per point;
    * :meth:`finish` -- the one final line, in every mode.
    """

    def __init__(self, stream=None, enabled=True, mode=None, clock=None, log_interval_s=30.0, min_s=3.0, trace=None,
                 heartbeat=None):
        self.stream = stream or sys.stderr
        self.mode = mode or stream_mode(self.stream, enabled)
        if self.mode not in MODES:
            raise ValueError(f"Progress mode {self.mode!r}: one of {', '.join(MODES)}")
        self.enabled = self.mode != "quiet"
        self.clock = clock or time.perf_counter
        self.log_interval_s = float(log_interval_s)
        self.min_s = float(min_s)
        self.trace = trace
        self.heartbeat = (clock is None) if heartbeat is None else bool(heartbeat)
        self._lock = threading.RLock()
        self._beat_stop = None
        self._eta_mark = None
        self.t0 = self.clock()
        self.stage_t0 = self.work_t0 = self.t0
        self.stage = None
        # the overall plan: stage -> expected cost (s), and what the finished stages measured
        self.planned = {}
        self.finished = {}           # stage -> (expected cost, wall s)
        # the current stage's units
        self.total_cost = None
        self.done_cost = 0.0
        self.units_total = self.units_done = 0
        self.label = ""
        self._last_line = None
        self._last_quarter = 0
        self._tty_dirty = False
        # sweep points
        self.total = self.done_points = self.failed = 0
        self._cost = None
        self._fmt = "[{}]"

    # ---------------------------------------------------------------- plan and stages
    def elapsed(self):
        return self.clock() - self.t0

    def plan(self, costs):
        """The expected cost (s) of each stage of the run, in order: ``{stage: cost}``."""
        self.planned = {str(k): max(float(v), 0.0) for k, v in costs.items()}
        return self

    def start(self, name, cost=None):
        """A stage begins (``cost``: its expected cost, s, if not in the plan)."""
        self._end_line()
        self.stage, self.stage_t0 = name, self.clock()
        self.work_t0 = self.stage_t0
        if cost is not None:
            self.planned[name] = max(float(cost), 0.0)
        self.total_cost, self.done_cost = None, 0.0
        self.units_total = self.units_done = 0
        self.label, self._last_quarter = "", 0
        self._eta_mark = None
        self._last_line = self.stage_t0
        if self.trace is not None:
            self.trace.append({"event": "start", "t": self.stage_t0 - self.t0, "stage": name,
                               "run_eta_s": self.overall_eta() if self.planned else None})
        expected = self.planned.get(name)
        tail = "" if expected is None else f" (expected {hms(expected * self.speed_factor())}" + (
            f", run ETA {hms(self.overall_eta())})" if len(self.planned) > 1 else ")")
        self._print(f"[{self.elapsed():7.1f} s] {name} ...{tail}")
        self._start_beat()

    def _start_beat(self):
        self._stop_beat()
        if not (self.enabled and self.heartbeat):
            return
        stop = self._beat_stop = threading.Event()
        interval = 1.0 if self.mode == "tty" else self.log_interval_s
        poll = min(0.5, interval / 4)

        def beat():
            while not stop.wait(poll):
                self._report(beat=True)

        threading.Thread(target=beat, daemon=True, name="progress-heartbeat").start()

    def _stop_beat(self):
        if self._beat_stop is not None:
            self._beat_stop.set()
            self._beat_stop = None

    def done(self, name, extra=""):
        self._stop_beat()
        self._end_line()
        dt = self.clock() - self.stage_t0
        # what this stage measured: its declared work done (a stage that failed part-way counts what it did),
        # else its planned cost
        expected = self.done_cost if self.total_cost else self.planned.get(name)
        if expected:
            self.finished[name] = (expected, dt)
        elif name in self.planned:
            self.finished[name] = (0.0, 0.0)
        self.stage, self.total_cost = None, None
        if self.trace is not None:
            self.trace.append({"event": "done", "t": self.clock() - self.t0, "stage": name, "wall_s": dt})
        self._print(f"[{self.elapsed():7.1f} s] {name} done in {dt:.1f} s {extra}".rstrip())

    # ---------------------------------------------------------------- units of work
    def work(self, total_cost, units=None, label="units"):
        """Declare the current stage's work: ``total_cost`` (s, expected) in ``units`` units."""
        self.total_cost = max(float(total_cost), 1e-12)
        self.done_cost = 0.0
        self.work_t0 = self.clock()
        self.units_total, self.units_done = int(units or 0), 0
        self.label = label
        self._eta_mark = None
        if self.stage is not None and self.stage not in self.planned:
            self.planned[self.stage] = self.total_cost
        return self

    def advance(self, cost=1.0, units=1, label=None):
        """``units`` units of expected ``cost`` (s) are done."""
        if self.total_cost is None:
            self.work(cost, units)
        with self._lock:
            self.done_cost = min(self.done_cost + max(float(cost), 0.0), self.total_cost)
            self.units_done += int(units)
            if label:
                self.label = label
            self._eta_mark = None
            self._eta_mark = (self.clock(), self.stage_eta())
        self._report()

    def fraction(self):
        """Share of the current stage's expected cost done (0 without declared work)."""
        if not self.total_cost:
            return 0.0
        return min(self.done_cost / self.total_cost, 1.0)

    def speed_factor(self):
        """Measured wall / expected cost over the finished stages and the current one's done units.

        Starts from :data:`PRIOR_S` seconds of work at the expected speed (factor 1), so that a few
        short stages cannot swing it.
        """
        exp = PRIOR_S + sum(e for e, _ in self.finished.values())
        wall = PRIOR_S + sum(w for _, w in self.finished.values())
        if self.total_cost and self.done_cost > 0:
            exp += self.done_cost
            wall += self.clock() - self.work_t0
        return wall / exp

    def stage_eta(self):
        """Seconds left in the current stage (None without declared work)."""
        if self.total_cost is None:
            return None
        left = max(self.total_cost - self.done_cost, 0.0)
        wall = self.clock() - self.work_t0
        if self._eta_mark is not None and self.done_cost > 0:
            # between units: count down from the ETA at the last unit; past it, the measured speed again
            t_mark, eta_mark = self._eta_mark
            left_now = eta_mark - (self.clock() - t_mark)
            if left_now > 0:
                return left_now
        if self.done_cost > 0:
            # this stage's measured speed, steadied on its first units by a small prior share of the
            # speed measured before it (PRIOR_SHARE of the stage's cost at the earlier speed)
            prior = PRIOR_SHARE * self.total_cost
            f = self._speed_before()
            return (wall + prior * f) / (self.done_cost + prior) * left
        # nothing measured in this stage yet: the speed of the stages before it
        return max(left * self._speed_before() - wall, 0.0)

    def _speed_before(self):
        exp = PRIOR_S + sum(e for e, _ in self.finished.values())
        wall = PRIOR_S + sum(w for _, w in self.finished.values())
        return wall / exp

    def overall_eta(self):
        """Seconds left in the whole planned run: this stage's ETA plus the stages still to run."""
        f = self.speed_factor()
        later = [s for s in self.planned if s not in self.finished and s != self.stage]
        rest = sum(self.planned[s] for s in later) * f
        if self.stage is None:
            return rest
        eta = self.stage_eta()
        if eta is None:
            eta = max(self.planned.get(self.stage, 0.0) * f - (self.clock() - self.stage_t0), 0.0)
        return eta + rest

    def bar(self, label, k, n):
        """``k`` of ``n`` equal units are done (the batch runners' interface); a new label or
        count starts a new batch of ``n`` units of cost 1 in the current stage."""
        n = max(int(n), 1)
        if self.total_cost is None or self.label != label or self.units_total != n or k < self.units_done:
            self.work(float(n), n, label)
        step = self.total_cost / n
        self.advance(step * (k - self.units_done), k - self.units_done)

    def ticker(self, name, expected_s):
        """A context manager for one piece of work that reports no units (one simulation, one
        optimisation): past :attr:`min_s`, a line (live on a terminal, every ``log_interval_s`` on a
        log) with the elapsed time and ``ETA ~ expected x speed - elapsed``, from a thread; the
        speed factor is the measured one (1 in a fresh reporter: the ETA is then the cost model's)."""
        return _Ticker(self, name, float(expected_s))

    def sweep_reporter(self, keys, costs, workers, first=0.0, ident=None):
        """A reporter for :func:`ride_opt.sweep.runner.run_sweep` (``update(point, row)``) over the
        current stage's work (declared with :meth:`work` as ``first + sum(costs) / workers``).

        ``keys`` and ``costs`` are the points' identities (``ident(point)``, default ``point.key``)
        and expected costs in the order the sweep hands them out; the share done is a
        :class:`BatchEstimate` (points in flight counted by their time); ``first`` (e.g. the pool
        start) counts as done with the first point.  A point whose identity is not in ``keys`` counts
        as an average point, and the line says how many there were (the ETA is then approximate).
        """
        return _SweepPart(self, list(keys), list(costs), workers, first, ident)

    # ---------------------------------------------------------------- output
    def status_line(self):
        """The current stage's progress line."""
        width = 24
        frac = self.fraction()
        fill = int(width * frac)
        count = f" {self.units_done}/{self.units_total}" if self.units_total else ""
        eta = self.stage_eta()
        text = (f"    {self.stage or ''}{': ' if self.stage and self.label else ''}{self.label} "
                f"[{'#' * fill}{'.' * (width - fill)}]{count} {100 * frac:3.0f} %, "
                f"elapsed {hms(self.clock() - self.stage_t0)}, ETA {hms(eta) if eta is not None else '?'}")
        if len(self.planned) > 1 and self.stage in self.planned:
            text += f" (run ETA {hms(self.overall_eta())})"
        return text

    def _report(self, beat=False):
        with self._lock:
            now = self.clock()
            if self.trace is not None and not beat:
                self.trace.append({"event": "advance", "t": now - self.t0, "stage": self.stage, "label": self.label,
                                   "fraction": self.fraction(), "stage_eta_s": self.stage_eta(),
                                   "run_eta_s": self.overall_eta() if self.planned else None})
            if not self.enabled or self.total_cost is None or now - self.work_t0 < self.min_s:
                return
            since = now - (self._last_line or self.stage_t0)
            if self.mode == "tty":
                if (beat and since >= 1.0) or (not beat and (self.fraction() >= 1.0 or since >= 0.25)):
                    self.stream.write("\r" + self.status_line().ljust(110))
                    self._tty_dirty = True
                    self._last_line = now
                    self.stream.flush()
                return
            quarter = int(4 * self.fraction() + 1e-9)
            if (quarter > self._last_quarter and not beat) or since >= self.log_interval_s:
                self._last_quarter = max(quarter, self._last_quarter)
                self._last_line = now
                self.stream.write(self.status_line() + "\n")
                self.stream.flush()

    def _end_line(self):
        if self._tty_dirty:
            self.stream.write("\n")
            self.stream.flush()
            self._tty_dirty = False

    def finish(self, text):
        """The one final summary line (printed in every mode, quiet included)."""
        self._stop_beat()
        self._end_line()
        print(text, file=self.stream, flush=True)

    # ---------------------------------------------------------------- sweep points
    def points(self, total, skipped=0, workers=1, cost=None, pending=()):
        """Begin a sweep of ``total`` points (``skipped`` found done); ``cost(point)`` weighs the ETA."""
        self.total, self.done_points, self.failed = int(total), 0, 0
        self._cost = cost
        self.total_cost = sum(cost(p) for p in pending) if cost is not None else None
        self.done_cost = 0.0
        self.t0 = self.stage_t0 = self.work_t0 = self.clock()
        self._fmt = f"[{{:{len(str(total))}d}}/{total}]"
        self._print(f"sweep: {total} points to evaluate on {workers} worker{'s' if workers != 1 else ''}"
                    + (f", {skipped} already done (skipped)" if skipped else ""))
        return self

    def update(self, point, row):
        """One line for a completed point (``row``: its result row)."""
        self.done_points += 1
        self.failed += row["status"] != "ok"
        elapsed = self.clock() - self.t0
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
            with self._lock:
                self._end_line()
                print(text, file=self.stream, flush=True)


class BatchEstimate:
    """The share of a batch done, for units handed out in order to ``workers`` processes.

    A unit counts fully when it completes; a unit in flight (started, as the executors do, when
    a worker frees: the first ``workers`` units at once, then one per completion) counts by
    the time it has run at the speed measured on the completed units (at most 90 % of its
    cost), so that a few long units in flight neither stall the ETA nor make it jump.

    Parameters
    ----------
    costs : sequence of float
        Expected cost of each unit, in the order they are handed out.
    workers : int
    clock : callable, optional
        Seconds (default ``time.perf_counter``).
    """

    def __init__(self, costs, workers, clock=None):
        self.clock = clock or time.perf_counter
        self.costs = [float(c) for c in costs]
        self.total = sum(self.costs) or 1e-12
        self.workers = max(1, min(int(workers), len(self.costs) or 1))
        t0 = self.clock()
        self.begun = {k: t0 for k in range(min(self.workers, len(self.costs)))}
        self.next = len(self.begun)
        self.done_cost = self.done_wall = 0.0
        self.completed = set()

    def complete(self, k):
        """Unit ``k`` (its position in ``costs``) completed: returns the share of the batch done."""
        now = self.clock()
        if k not in self.completed:
            self.completed.add(k)
            self.done_cost += self.costs[k]
            self.done_wall += now - self.begun.pop(k, now)
        if self.next < len(self.costs):
            self.begun[self.next] = now
            self.next += 1
        rate = self.done_wall / self.done_cost if self.done_cost > 0 and self.done_wall > 0 else None
        flying = 0.0
        if rate:
            flying = sum(min((now - t) / rate, 0.9 * self.costs[j]) for j, t in self.begun.items())
        return min((self.done_cost + flying) / self.total, 1.0)


class _Ticker:
    """:meth:`Progress.ticker`: a thread printing the elapsed time and the ETA of one piece of work."""

    def __init__(self, progress, name, expected_s):
        self.p, self.name, self.expected = progress, name, expected_s
        self._stop = None
        self._thread = None
        self.shown = False

    def line(self):
        el = self.p.clock() - self.t0
        exp = self.expected * self.p.speed_factor()
        eta = f"ETA ~{hms(exp - el)}" if exp > el else "longer than expected"
        return f"    {self.name}: elapsed {hms(el)}, {eta} (expected {hms(exp)})"

    def _run(self):
        interval = 0.25 if self.p.mode == "tty" else self.p.log_interval_s
        next_t = self.t0 + max(self.p.min_s, interval if self.p.mode != "tty" else self.p.min_s)
        poll = 0.05 if self.p.mode == "tty" else min(0.5, interval / 4)
        while not self._stop.wait(poll):
            now = self.p.clock()
            if now >= next_t:
                self.shown = True
                if self.p.mode == "tty":
                    self.p.stream.write("\r" + self.line().ljust(100))
                    self.p._tty_dirty = True
                else:
                    self.p.stream.write(self.line() + "\n")
                self.p.stream.flush()
                next_t = now + interval

    def __enter__(self):
        import threading

        self.t0 = self.p.clock()
        if self.p.enabled:
            self._stop = threading.Event()
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        if self._thread is not None:
            self._stop.set()
            self._thread.join()
            if self.shown:
                self.p._end_line()
                self.p.stream.write(f"    {self.name}: done in {self.p.clock() - self.t0:.1f} s\n")
                self.p.stream.flush()
        return False


class _SweepPart:
    """``run_sweep``'s reporter interface (``update(point, row)``) on a :class:`Progress` stage."""

    def __init__(self, parent, keys, costs, workers, first=0.0, ident=None):
        self.parent, self.first = parent, float(first)
        self.ident = ident or (lambda point: point.key)
        self.position = {k: i for i, k in enumerate(keys)}
        if len(self.position) != len(keys):
            raise ValueError("sweep_reporter: two points with the same identity")
        self.batch = BatchEstimate(costs, workers, clock=parent.clock)
        self.span = self.batch.total / self.batch.workers
        self.enabled = parent.enabled
        self.failed = self.unplanned = 0
        self.extra = 0.0

    def update(self, point, row):
        self.failed += row.get("status") != "ok"
        k = self.position.get(self.ident(point))
        if k is None:   # not a planned point: an average one, said on the line
            self.unplanned += 1
            self.extra += self.batch.total / max(len(self.batch.costs), 1)
            share = self.batch.done_cost / self.batch.total
        else:
            share = self.batch.complete(k)
        target = self.first + min(share + self.extra / self.batch.total, 1.0) * self.span
        notes = ([f"{self.failed} failed"] if self.failed else []) + \
            ([f"{self.unplanned} not in the ETA plan"] if self.unplanned else [])
        self.parent.advance(max(target - self.parent.done_cost, 0.0), 1,
                            label=f"ensemble points ({', '.join(notes)})" if notes else None)


class StageWork:
    """The units of work of a stage (or of a part of one) on a progress reporter, advanced as they finish.

    Parameters
    ----------
    progress : Progress, a reporter with ``to(fraction)``, or None
        A :class:`~ride_opt.runtime.progress.Progress` gets the units as its current stage's
        work; a reporter (:meth:`part` of an outer ``StageWork``) is moved to the share of the
        units done; None does nothing.
    units : sequence of (label, cost)
        In order; ``cost`` in the expected seconds (e.g. :mod:`ride_opt.study.costs`).
    """

    def __init__(self, progress, units):
        self.progress = progress
        self.units = list(units)
        self.cost = dict(self.units)
        self.total = sum(c for _, c in self.units) or 1e-12
        self.advanced = {}           # label -> cost already reported for it
        self.whole = isinstance(progress, Progress)
        if self.whole:
            progress.work(self.total, None, label=self.units[0][0] if self.units else "")

    def _next_label(self, label):
        names = [n for n, _ in self.units]
        k = names.index(label) + 1 if label in names else len(names)
        return names[k] if k < len(names) else label

    def _move(self, label, cost, units, shown):
        if cost <= 0 and not units and shown == label:
            return
        self.advanced[label] = self.advanced.get(label, 0.0) + cost
        if self.progress is None:
            return
        if self.whole:
            self.progress.advance(cost, units, label=shown)
        else:
            self.progress.to(sum(self.advanced.values()) / self.total, label=shown)

    def done(self, label):
        """Unit ``label`` has finished."""
        self._move(label, max(self.cost[label] - self.advanced.get(label, 0.0), 0.0), 1, self._next_label(label))

    def within(self, label, fraction, shown=None):
        """Unit ``label`` is ``fraction`` done (``shown``: the text of the progress line, default ``label``)."""
        target = self.cost[label] * min(max(float(fraction), 0.0), 1.0)
        self._move(label, max(target - self.advanced.get(label, 0.0), 0.0), 0, shown or label)

    def part(self, label):
        """A ``start``/``bar``/``to`` reporter inside unit ``label`` (None without progress); call
        :meth:`done` after the unit."""
        return None if self.progress is None else _UnitReporter(self, label)


class _UnitReporter:
    """Progress inside one :class:`StageWork` unit, for code that reports with ``start``/``bar``/``to``."""

    def __init__(self, work, label):
        self._stage, self.label = work, label
        self.enabled = getattr(work.progress, "enabled", True)

    def start(self, name, cost=None):
        """Library code naming its work (e.g. the damping map): kept as the unit's label."""

    def done(self, name=None, extra=""):
        """Library code closing its work: the unit is closed by its stage."""

    def bar(self, label, k, n):
        self._stage.within(self.label, k / max(int(n), 1), f"{self.label} {k}/{n}")

    def to(self, fraction, label=None):
        self._stage.within(self.label, fraction, label)
