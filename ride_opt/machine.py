"""Where a study or benchmark ran: CPU model, cores, OS, Python and library versions."""

from __future__ import annotations

import os
import platform
from collections.abc import Sequence
from typing import Any


def cpu_model() -> str:
    """CPU model name (from /proc/cpuinfo on Linux, else ``platform``)."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:  # pragma: no cover - not Linux
        pass
    return cpu


def library_versions(modules: Sequence[str] = ("numpy", "scipy", "casadi", "osqp", "matplotlib")) -> dict[str, str]:
    """``{module: version}`` (None where a module is missing)."""
    out = {}
    for mod in modules:
        try:
            out[mod] = __import__(mod).__version__
        except Exception:  # pragma: no cover
            out[mod] = None
    return out


def machine_info() -> dict[str, Any]:
    """Host, CPU model, cores, OS, Python and key library versions."""
    return {"host": platform.node(), "cpu": cpu_model(), "cores": os.cpu_count(),
            "os": f"{platform.system()} {platform.release()}", "python": platform.python_version(),
            "libraries": library_versions()}


def machine_line() -> str:
    """One line describing the machine, printed by every benchmark."""
    return (f"machine: {cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"{platform.system()}")
