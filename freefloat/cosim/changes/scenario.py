"""OSP scenario files (libcosim's format, `cosim::parse_scenario`), JSON or YAML:

    description: free text (optional)
    defaults: {model, variable, action}     # used where an event leaves them out (optional)
    events:
      - {time: 2.0, model: plant, variable: "base_wrench[1]", action: override, value: 50}
      - {time: 2.5, model: plant, variable: "base_wrench[1]", action: reset}
    end: 10.0                                # optional

`time` and `end` are seconds from the start of the run; `model` is a component (libcosim: a
simulator's instance name) and `variable` one of its FMU's variables; `action` is override,
bias or reset; `value` (not for reset) is a number for Real, an integer for Integer and true
or false for Boolean variables. libcosim ignores keys it does not know; here they are an
error, so that a misspelt key is not silently dropped. This module reads the file's shape;
the system checks names, actions, times and types (modifiers.Changes.schedule) before any
FMU is loaded.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from freefloat.errors import ScenarioError

TOP_KEYS = ("description", "defaults", "events", "end")
DEFAULT_KEYS = ("model", "variable", "action")
EVENT_KEYS = ("time", "model", "variable", "action", "value")
SUFFIXES = (".json", ".yml", ".yaml")


@dataclass
class Event:
    time: float
    model: str
    variable: str
    action: str
    value: object           # None for reset
    where: str              # 'file: event 3' for messages


@dataclass
class Scenario:
    events: list[Event]
    end: float | None = None
    description: str = ""
    origin: str = "scenario"
    source: dict = field(default_factory=dict)


def load_scenario(source: str | Path | Mapping | Scenario) -> Scenario:
    """Reads a scenario from a .json/.yml/.yaml file or from its content as a mapping."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        return parse_scenario(dict(source), "scenario")
    path = Path(source)
    if path.suffix.lower() not in SUFFIXES:
        raise ScenarioError(f"{path}: a scenario file is .json, .yml or .yaml")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(f"{path}: cannot read the scenario: {e.strerror}") from None
    return parse_scenario(_parse_text(text, path), path.name)


def _parse_text(text: str, path: Path) -> object:
    if path.suffix.lower() == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as e:
            raise ScenarioError(f"{path}: line {e.lineno}: not valid JSON: {e.msg}") from None
    import yaml
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(e, "problem", None) or "syntax error"
        raise ScenarioError(f"{path}: {line}not valid YAML: {problem}") from None


def _number(x: object, what: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or x != x:
        raise ScenarioError(f"{what} must be a number of seconds, not {x!r}")
    return float(x)


def _keys(d: object, allowed: tuple[str, ...], what: str) -> dict:
    if not isinstance(d, dict):
        raise ScenarioError(f"{what} must be a mapping, not {type(d).__name__}")
    unknown = [k for k in d if k not in allowed]
    if unknown:
        raise ScenarioError(f"{what}: unknown key '{unknown[0]}' (expected "
                            f"{', '.join(allowed)})")
    return d


def parse_scenario(doc: object, origin: str) -> Scenario:
    """A Scenario from the parsed document; origin names it in messages."""
    doc = _keys(doc, TOP_KEYS, origin)
    defaults = _keys(doc.get("defaults") or {}, DEFAULT_KEYS, f"{origin}: defaults")
    raw = doc.get("events")
    if not isinstance(raw, list):
        raise ScenarioError(f"{origin}: 'events' must be a list of events")
    events = [_event(e, defaults, f"{origin}: event {i}") for i, e in enumerate(raw, 1)]
    end = doc.get("end")
    if end is not None:
        end = _number(end, f"{origin}: end")
        if not end > 0:
            raise ScenarioError(f"{origin}: end must be > 0 s, not {end:g}")
    return Scenario(events, end, str(doc.get("description") or ""), origin, doc)


def _event(e: object, defaults: dict, where: str) -> Event:
    e = _keys(e, EVENT_KEYS, where)
    if "time" not in e:
        raise ScenarioError(f"{where}: no 'time'")
    time = _number(e["time"], f"{where}: time")
    fields = {}
    for key in ("model", "variable", "action"):
        value = e.get(key, defaults.get(key))
        if value is None:
            raise ScenarioError(f"{where}: no '{key}', and none in defaults")
        fields[key] = str(value)
    where = f"{where} (t={time:g} s, {fields['model']}.{fields['variable']})"
    if fields["action"] != "reset" and "value" not in e:
        raise ScenarioError(f"{where}: action '{fields['action']}' needs a 'value'")
    return Event(time, fields["model"], fields["variable"], fields["action"], e.get("value"),
                 where)
