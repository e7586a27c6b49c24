"""The TOML text of a generated scenario: tables, arrays of tables, numbers, strings, inline tables.

Only what a scenario file holds is written. Floats are written with Python's shortest round-trip
``repr``, so the file reads back to the same numbers, bit for bit.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["scenario_text"]


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"{v!r}: not a TOML number of a scenario")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a TOML basic string is a JSON string
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"{type(v).__name__}: not a scenario value")


def scenario_text(doc: dict[str, Any], comments: list[str] = ()) -> str:
    """``doc`` as TOML: its plain keys first, then each table, then each array of tables
    (``vehicle`` as ``[[vehicle]]``), preceded by ``comments`` (``# …`` lines)."""
    lines = [f"# {c}" for c in comments]
    tables = {k: v for k, v in doc.items() if isinstance(v, dict)}
    arrays = {k: v for k, v in doc.items() if isinstance(v, list) and v and isinstance(v[0], dict)}
    lines += [f"{k} = {_value(v)}" for k, v in doc.items() if k not in tables and k not in arrays]
    for name, table in tables.items():
        lines += ["", f"[{name}]", *(f"{k} = {_value(v)}" for k, v in table.items())]
    for name, items in arrays.items():
        for item in items:
            lines += ["", f"[[{name}]]", *(f"{k} = {_value(v)}" for k, v in item.items())]
    return "\n".join(lines) + "\n"
