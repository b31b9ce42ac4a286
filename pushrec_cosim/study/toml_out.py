"""A small TOML writer for resolved study files (tables of scalars, lists, inline tables)."""

from __future__ import annotations

import json
import math
from typing import Any


def dumps(data: dict[str, Any]) -> str:
    """TOML text of a nested mapping; ``None`` values are left out."""
    lines: list[str] = []
    _table(data, [], lines)
    return "\n".join(lines).strip() + "\n"


def _table(d: dict[str, Any], path: list[str], lines: list[str]) -> None:
    inline = {k: v for k, v in d.items()
              if v is not None and (not isinstance(v, dict) or _inline(k, path))}
    tables = {k: v for k, v in d.items() if isinstance(v, dict) and k not in inline}
    if path and (inline or not tables):
        lines.append(f"\n[{'.'.join(_key(p) for p in path)}]")
    for k, v in inline.items():
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in tables.items():
        _table(v, [*path, k], lines)


def _inline(k: str, path: list[str]) -> bool:
    """Design factors and reference values are inline tables."""
    return (path == ["design"] and k == "factors") or path[:1] == ["reference"] \
        or path[:2] == ["design", "factors"]


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError("TOML output of a non-finite number")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        items = [f"{_key(k)} = {_value(x)}" for k, x in v.items() if x is not None]
        return "{ " + ", ".join(items) + " }"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")
