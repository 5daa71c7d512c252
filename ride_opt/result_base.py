"""What every result object of ride_opt shares (:class:`ResultMixin`) and the strict JSON of ``--json``.

The result classes of the API (:mod:`ride_opt.results`) and library results that fit as they are
(:class:`ride_opt.analysis.static.StaticLoads`) take :class:`ResultMixin`: ``to_json()``, ``text()`` /
``str()``, a short readable ``repr`` and an HTML table for notebooks (``_repr_html_``).
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, cast

__all__ = ["ResultMixin", "jsonable", "jsonable_dict", "strict_json"]


def strict_json(obj: Any) -> tuple[Any, dict[str, str]]:
    """``obj`` as JSON-ready data: numpy converted, every NaN/infinity replaced by null.

    Returns ``(data, undefined)`` where ``undefined`` maps the JSON path of each replaced
    value to the reason it is null.
    """
    undefined: dict[str, str] = {}

    def conv(x: Any, path: str) -> Any:
        if hasattr(x, "to_dict") and not isinstance(x, dict):
            x = x.to_dict()
        try:
            import numpy as np

            if isinstance(x, np.ndarray):
                x = x.tolist()
            elif isinstance(x, np.generic):
                x = x.item()
        except ImportError:  # pragma: no cover
            pass
        if isinstance(x, float) and not math.isfinite(x):
            undefined[path or "$"] = f"not a finite number ({x!r}): undefined for this input"
            return None
        if isinstance(x, dict):
            return {str(k): conv(v, f"{path}.{k}" if path else str(k)) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [conv(v, f"{path}[{i}]") for i, v in enumerate(x)]
        if isinstance(x, Path):
            return str(x)
        return x

    return conv(obj, ""), undefined


def jsonable(obj: Any) -> Any:
    """``obj`` as strict JSON data (numpy converted; NaN/infinity as null, listed under ``"undefined"``).

    The conversion of ``ride-opt --json`` (:func:`ride_opt.cli.commands._common.strict_json`), so
    ``to_dict()`` and the command line print the same data.
    """
    data, undefined = strict_json(obj)
    if undefined and isinstance(data, dict):
        data["undefined"] = undefined
    return data


def jsonable_dict(obj: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`jsonable` of a mapping (what every ``to_dict()`` returns): the same data, typed as a dict."""
    return cast("dict[str, Any]", jsonable(obj))


def _fmt(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, float):
        return f"{value:.5g}" if math.isfinite(value) else str(value)
    if isinstance(value, str):
        return value if len(value) <= 60 else value[:57] + "..."
    return str(value)


def _leaves(data: Any, prefix: str = "", depth: int = 0) -> list[tuple[str, Any]]:
    """Scalar leaves of nested dicts as ``(dotted.key, value)``; lists shown by their length."""
    out: list[tuple[str, Any]] = []
    if isinstance(data, dict):
        for k, v in data.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(v, dict) and depth < 2:
                out += _leaves(v, key, depth + 1)
            elif isinstance(v, (list, tuple)):
                if all(not isinstance(x, (dict, list, tuple)) for x in v) and len(v) <= 6:
                    out.append((key, "[" + ", ".join(_fmt(x) for x in v) + "]"))
                else:
                    out.append((key, f"<{len(v)} items>"))
            elif isinstance(v, dict):
                out.append((key, f"<{len(v)} entries>"))
            else:
                out.append((key, v))
    return out


class ResultMixin:
    """Shared behaviour of the result objects: ``to_json``, ``text``, ``repr``, ``_repr_html_``.

    A class sets :attr:`_headline` to the attribute names its ``repr`` shows and defines
    ``to_dict()`` and ``text()``.
    """

    _headline: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - every result class defines it
        raise NotImplementedError

    def text(self) -> str:
        """Plain-text summary (the default: the scalar entries of :meth:`to_dict`)."""
        return "\n".join(f"{k}: {_fmt(v)}" for k, v in _leaves(self.to_dict()))

    def to_json(self, indent: int | None = 2) -> str:
        """:meth:`to_dict` as strict JSON text (``allow_nan=False``)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def __str__(self) -> str:
        return self.text()

    def __repr__(self) -> str:
        parts = []
        for name in self._headline:
            value = getattr(self, name)
            if isinstance(value, dict):
                shown = "{" + ", ".join(f"{k}: {_fmt(v)}" for k, v in list(value.items())[:4]) \
                        + (", ..." if len(value) > 4 else "") + "}"
            elif isinstance(value, (list, tuple)):
                shown = ("[" + ", ".join(_fmt(x) for x in value) + "]"
                         if len(value) <= 16 and all(isinstance(x, (int, float, str)) for x in value)
                         else f"<{len(value)} items>")
            else:
                shown = repr(value) if isinstance(value, str) else _fmt(value)
            parts.append(f"{name}={shown}")
        return f"{type(self).__name__}(" + ", ".join(parts) + ")"

    def _repr_html_(self) -> str:
        """An HTML table of the scalar entries of :meth:`to_dict` (and the first table of rows)."""
        data = self.to_dict()
        rows = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(_fmt(v))}</td></tr>"
                       for k, v in _leaves(data)[:80])
        out = f"<table><caption>{html.escape(type(self).__name__)}</caption>{rows}</table>"
        table = next((v for v in data.values() if isinstance(v, list) and v and all(isinstance(r, dict) for r in v)),
                     None)
        if table:
            cols = [c for c in table[0] if not isinstance(table[0][c], (dict, list))][:14]
            head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
            body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>" for c in cols) + "</tr>"
                           for r in table[:50])
            out += f"<table><tr>{head}</tr>{body}</table>"
        return out
