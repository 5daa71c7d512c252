"""Interrupts (Ctrl-C, SIGTERM) that are never lost, even when a C extension swallows them.

Python turns SIGINT into a ``KeyboardInterrupt`` raised wherever the main thread is
running.  If that is inside CasADi (SWIG's overload resolution clears a Python error
raised while it converts an argument and tries the next overload), the exception is
gone and the program goes on as if no key had been pressed: a sweep whose parent was
building its model when Ctrl-C arrived went on to evaluate minutes of points.

:func:`latched` installs handlers that raise the interrupt as before *and* remember it;
:func:`check` raises a remembered interrupt again, and is called where a long run can
stop cleanly (between the points of a sweep, in every wait for the workers of
:mod:`ride_opt.runtime.executors`).  An exception of another kind that leaves a
:func:`latched` block while an interrupt is remembered (e.g. an error CasADi raised
because the interrupt broke its call) becomes the interrupt, chained to it.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Any, Callable, Dict, Iterator, Optional

#: the interrupt not yet acted on: ``(signum, exception factory)``
_pending: Optional[tuple] = None
#: nesting depth of :func:`latched` (the outermost block forgets the interrupt when it ends)
_depth = 0


def _keyboard_interrupt(signum: int) -> BaseException:
    return KeyboardInterrupt()


def pending() -> Optional[int]:
    """The signal number of an interrupt that arrived in a :func:`latched` block and was not yet acted on."""
    return None if _pending is None else _pending[0]


def check() -> None:
    """Raise the remembered interrupt (once), if any; a no-op otherwise.

    Raises
    ------
    KeyboardInterrupt
        Or the exception the handler of that signal makes (e.g. ``SweepTerminated``).
    """
    global _pending
    if _pending is not None:
        signum, make = _pending
        _pending = None
        raise make(signum)


@contextmanager
def latched(factories: Optional[Dict[int, Callable[[int], BaseException]]] = None) -> Iterator[None]:
    """Within the block, remember every interrupt so that :func:`check` can raise it again.

    Parameters
    ----------
    factories : dict, optional
        Signal number -> function of the signal number returning the exception to raise
        (default: SIGINT -> ``KeyboardInterrupt``).  SIGINT is always latched.

    Notes
    -----
    Signal handlers can only be set from the main thread: elsewhere the block changes
    nothing.  Blocks nest; an inner block may add signals, and the handlers of the
    enclosing block come back when it ends.
    """
    global _depth, _pending
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    makers = {signal.SIGINT: _keyboard_interrupt, **(factories or {})}

    def handler(signum: Any, frame: Any) -> None:
        global _pending
        make = makers[signum]
        if _pending is None:
            _pending = (signum, make)
        raise make(signum)

    old = {s: signal.signal(s, handler) for s in makers}
    _depth += 1
    try:
        yield
    except Exception as exc:
        if _pending is None:
            raise
        signum, make = _pending
        _pending = None
        raise make(signum) from exc
    finally:
        _depth -= 1
        for s, h in old.items():
            signal.signal(s, h)
        if _depth == 0:
            _pending = None
