"""A study file's TOML read with errors a user can act on: the file, the line and the key.

tomllib says "Cannot overwrite a value (at line 16, column 1)", or "(at end of document)" with
no line at all, for a key given twice (`sample = 3` beside `[sample."..."]`, a typo of
`samples`). Here the definitions are found on the lines themselves and the error names both,
with the known key the value was likely meant for.
"""

from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path
from typing import Any, Iterable

from freefloat.errors import StudyError

_AT = re.compile(r"\s*\(at line (\d+), column \d+\)$")
_HEADER = re.compile(r"^\s*\[(\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^\s*((?:\"[^\"]*\"|'[^']*'|[A-Za-z0-9_.\- ]+?))\s*=")


def _unquote(key: str) -> str:
    return ".".join(p.strip().strip("\"'") for p in re.findall(r'"[^"]*"|\'[^\']*\'|[^.]+',
                                                               key.strip()))


def _definitions(text: str) -> list[tuple[int, str, str]]:
    """(line, full key, kind) of every table header and top-level or table key: kind
    'table', 'array' ([[...]], which may repeat) or 'value'."""
    out, table = [], ""
    for n, line in enumerate(text.splitlines(), 1):
        if m := _HEADER.match(line):
            table = _unquote(m.group(2))
            out.append((n, table, "array" if m.group(1) else "table"))
        elif m := _KEY.match(line):
            key = _unquote(m.group(1))
            out.append((n, f"{table}.{key}" if table else key, "value"))
    return out


def _twice(defs: list[tuple[int, str, str]]) -> tuple[tuple, tuple] | None:
    """The first key defined twice: a value again, or a table under a value."""
    for i, (a, key, kind) in enumerate(defs):
        if kind == "array":
            continue
        for b, other, okind in defs[i + 1:]:
            if other == key and not (kind == okind == "array") or \
                    (kind == "value" and other.startswith(key + ".")):
                return (a, key, kind), (b, other, okind)
    return None


def load_toml(path: Path, raw: bytes, known: Iterable[str]) -> dict[str, Any]:
    """The file's document; StudyError naming the file, the line and the key when it is not
    TOML."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise StudyError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})") \
            from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        message = str(e)
    m = _AT.search(message)
    what = _AT.sub("", message).removesuffix(" (at end of document)")
    lines = text.splitlines()
    if "overwrite" in what or "declare" in what or "redefine" in what:
        pair = _twice(_definitions(text))
        if pair is not None:
            (a, key, kind), (b, _, bkind) = pair
            # a value where a table of that name follows: a typo of another key, likely
            close = difflib.get_close_matches(key, [k for k in known if k != key], n=1)
            hint = f"; did you mean '{close[0]}'?" if close and bkind != "value" else ""
            raise StudyError(f"{path}:{b}: '{key}' is given twice, at line {a} "
                             f"(`{lines[a - 1].strip()}`) and line {b} "
                             f"(`{lines[b - 1].strip()}`){hint}")
    end = message.endswith("(at end of document)")
    if m is not None or end:  # at the end: the file stops inside what its last line began
        n = int(m.group(1)) if m is not None else len(lines)
        shown = lines[n - 1].strip() if 0 < n <= len(lines) else ""
        raise StudyError(f"{path}:{n}: not valid TOML: {what}" +
                         (f" (`{shown}`)" if shown else ""))
    raise StudyError(f"{path}: not valid TOML: {what}")
