"""Single-threaded BLAS for the many small dense products of the design objective.

The objective multiplies 30 x 30 by 30 x 800 complex matrices thousands of times; with
the multi-threaded OpenBLAS bundled with numpy, on a loaded 2-core machine, each call
was measured 10-20x slower than single-threaded (thread hand-off dominates).  This
context manager limits every BLAS library loaded in the process (OpenBLAS, MKL, BLIS --
whichever numpy uses) to one thread with :mod:`threadpoolctl` and restores the previous
limits afterwards.  :func:`blas_info` tells which libraries it found (an empty list: numpy
uses no threaded BLAS, and the limit has nothing to act on).
"""

import contextlib
import sys
from collections.abc import Iterator
from typing import Any

from threadpoolctl import ThreadpoolController, threadpool_info

_CONTROLLER: dict[Any, Any] = {}


def _controller() -> Any:
    """One :class:`threadpoolctl.ThreadpoolController` (finding the libraries reads the process's memory
    map, ~6 ms: far more than a small objective evaluation), made again when modules were imported
    since (an import may have loaded another BLAS)."""
    n = len(sys.modules)
    if _CONTROLLER.get("modules") != n:
        _CONTROLLER.update(modules=n, controller=ThreadpoolController())
    return _CONTROLLER["controller"]


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the block with the BLAS libraries limited to one thread (restored on exit)."""
    with _controller().limit(limits=1, user_api="blas"):
        yield


def blas_info() -> list[dict[str, Any]]:
    """The BLAS thread pools threadpoolctl finds: ``[{"internal_api", "num_threads", "filepath", ...}]``."""
    return [d for d in threadpool_info() if d.get("user_api") == "blas"]
