"""A study file (DESIGN §10): the archive, the variants, fixed, sampled and explicit cases.

    ssp = "../dist/freefloat.ssp"          # relative to the study file
    variants = ["NoAdaptation", "SystemStructure", "Composite"]
    stop = 20.0                            # s
    step = 0.001                           # s
    samples = 64                           # N sampled cases
    seed = 2026
    timeout = 600                          # s per run (optional)
    batch = 50                             # runs per Dask task (optional; default: ~1 s)
    isolate = true                         # FMUs in processes of their own (optional: true,
                                           # "all", "replaced" or names; see Master)
    call_timeout = 60                      # s per FMI call of an isolated FMU (optional)

    [replace]                              # users' FMUs (optional): every variant ...
    controller = "my_controller.fmu"       # relative to the study file
    [replace.NoAdaptation]                 # ... or one variant
    controller = "other.fmu"

    [set]                                  # every case
    "trajectory.A" = 0.3
    [sample."plant.ft_noise_std[1]"]       # uniform, loguniform, normal, choice
    dist = "loguniform"
    low = 1e-3
    high = 1.0
    [target]                               # a rigid body (target.py)
    ...
    [[case]]                               # explicit cases, run first, in order
    "plant.target.mass" = 10.0

Case i (explicit cases first, then the N samples) is a pure function of (seed, i): its draws
come from numpy's SeedSequence(seed, spawn_key=(i,)), in the order of the file.
Everything is checked here, before anything runs; names are checked against the FMUs with
the master's own binding code (binding.resolve_override).
"""

from __future__ import annotations

import difflib
import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from freefloat import DIST_DIR
from freefloat.cosim.isolation.client import isolation
from freefloat.cosim.loading.archive import SspArchive
from freefloat.cosim.loading.binding import component_of, resolve_override
from freefloat.cosim.loading.modes import twin
from freefloat.cosim.loading.pipeline import bind_variant
from freefloat.errors import FreeFloatError, ParameterError, StudyError
from freefloat.study.target import TargetSpec, check_inertia, parse_target
from freefloat.study.tomlfile import load_toml

KEYS = {"ssp", "variants", "stop", "step", "samples", "seed", "timeout", "batch", "set",
        "sample", "target", "case", "replace", "isolate", "call_timeout"}
DEFAULT_TIMEOUT = 3600.0  # s: generous; a 20 s run takes seconds


@dataclass(frozen=True)
class Dist:
    """One distribution of a [sample.*] table (also used for the target's ranges)."""
    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator) -> Any:
        a = self.args
        if self.kind == "uniform":
            return float(rng.uniform(a[0], a[1]))
        if self.kind == "loguniform":
            return float(math.exp(rng.uniform(math.log(a[0]), math.log(a[1]))))
        if self.kind == "normal":
            return float(rng.normal(a[0], a[1]))
        if self.kind == "fixed":
            return a[0]
        return a[0][int(rng.integers(len(a[0])))]  # choice

    def examples(self) -> list[Any]:
        """Values whose type and settability the FMU check sees (the ends of a range)."""
        return list(self.args[0]) if self.kind == "choice" else [self.args[0]]


def _number(where: str, table: dict, key: str) -> float:
    if key not in table:
        raise StudyError(f"{where}: missing '{key}'")
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise StudyError(f"{where}: '{key}' = {v!r} is not a finite number")
    return float(v)


def parse_dist(where: str, spec: Any) -> Dist:
    """A distribution: a table with `dist`, a [low, high] pair (uniform) or a number (fixed)."""
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return Dist("fixed", (float(spec),))
    if isinstance(spec, list):
        if len(spec) != 2:
            raise StudyError(f"{where}: a range is [low, high], got {spec!r}")
        spec = {"dist": "uniform", "low": spec[0], "high": spec[1]}
    if not isinstance(spec, dict):
        raise StudyError(f"{where}: expected a table with 'dist', got {spec!r}")
    kind = spec.get("dist")
    allowed = {"uniform": {"low", "high"}, "loguniform": {"low", "high"},
               "normal": {"mean", "std"}, "choice": {"values"}}
    if kind not in allowed:
        raise StudyError(f"{where}: unknown distribution {kind!r} (known: "
                         f"{', '.join(allowed)})")
    extra = set(spec) - allowed[kind] - {"dist"}
    if extra:
        raise StudyError(f"{where}: '{sorted(extra)[0]}' is not a parameter of {kind} "
                         f"({', '.join(sorted(allowed[kind]))})")
    if kind == "choice":
        values = spec.get("values")
        if not isinstance(values, list) or not values:
            raise StudyError(f"{where}: choice needs a non-empty list 'values'")
        return Dist(kind, (tuple(values),))
    if kind == "normal":
        mean, std = _number(where, spec, "mean"), _number(where, spec, "std")
        if std < 0:
            raise StudyError(f"{where}: std = {std:g} < 0")
        return Dist(kind, (mean, std))
    low, high = _number(where, spec, "low"), _number(where, spec, "high")
    if low >= high:
        raise StudyError(f"{where}: low >= high ({low:g} >= {high:g})")
    if kind == "loguniform" and low <= 0:
        raise StudyError(f"{where}: loguniform needs low > 0 (low = {low:g})")
    return Dist(kind, (low, high))


@dataclass
class Study:
    """A parsed study. Case i's overrides: `case(i)`; the Parquet parameter columns:
    `columns`."""
    path: Path
    digest: str                       # sha256 of the study file's bytes
    ssp: Path
    variants: list[str]
    stop: float
    step: float
    samples: int
    seed: int
    timeout: float
    batch: int | None = None          # (case, variant) pairs per Dask task; None: the sweep's
    fixed: dict[str, Any] = field(default_factory=dict)
    sampled: dict[str, Dist] = field(default_factory=dict)
    target: TargetSpec | None = None
    cases: list[dict[str, Any]] = field(default_factory=list)
    replace: dict[str, dict[str, str]] = field(default_factory=dict)  # variant -> comp -> file
    isolate: Any = None               # Master's isolate
    call_timeout: float | None = None

    def run_options(self, variant: str) -> dict[str, Any]:
        """What a run of `variant` passes to Master besides the case: replace and isolate
        ("replaced" isolates nothing in a variant without replacements)."""
        replace = self.replace.get(variant) or None
        isolate = None if self.isolate == "replaced" and not replace else self.isolate
        return {"replace": replace, "isolate": isolate,
                "timeout": self.call_timeout if isolate else None}

    @property
    def n_cases(self) -> int:
        return len(self.cases) + self.samples

    @property
    def columns(self) -> list[str]:
        """Every parameter set or sampled by some case, in the order of the file."""
        names = list(self.fixed)
        names += [k for c in self.cases for k in c]
        names += list(self.sampled)
        if self.target is not None:
            names += self.target.keys()
        return list(dict.fromkeys(names))

    def case(self, i: int) -> dict[str, Any]:
        """The overrides of case i: [set], then the explicit case or the draws of sample
        i - len(cases) from SeedSequence(seed, spawn_key=(i,))."""
        if not 0 <= i < self.n_cases:
            raise IndexError(f"case {i} of {self.n_cases}")
        values = dict(self.fixed)
        if i < len(self.cases):
            values.update(self.cases[i])
            return values
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(i,)))
        values.update({k: d.draw(rng) for k, d in self.sampled.items()})
        if self.target is not None:
            values.update(self.target.draw(rng))
        return values


def load_study(path: str | Path) -> Study:
    """Reads and checks a study file (everything but the names against the FMUs: see
    `check_study`). Raises StudyError with a one-line message naming the file and the key."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise StudyError(f"{path}: cannot read the study file ({e.strerror})") from None
    doc = load_toml(path, raw, KEYS)
    name = path.name
    unknown = set(doc) - KEYS
    if unknown:
        key = sorted(unknown)[0]
        close = difflib.get_close_matches(key, sorted(KEYS), n=1)
        hint = f"did you mean '{close[0]}'? " if close else ""
        raise StudyError(f"{name}: unknown key '{key}' ({hint}known: "
                         f"{', '.join(sorted(KEYS))})")
    for key in ("variants", "stop", "step", "samples", "seed"):
        if key not in doc:
            raise StudyError(f"{name}: missing '{key}'")
    # relative to the study file; without it the archive of this checkout, as `freefloat run`
    ssp = path.parent / str(doc["ssp"]) if "ssp" in doc else DIST_DIR / "freefloat.ssp"
    variants = doc["variants"]
    if (not isinstance(variants, list) or not variants
            or not all(isinstance(v, str) and v for v in variants)):
        raise StudyError(f"{name}: 'variants' must be a non-empty list of .ssd names")
    if len(set(variants)) != len(variants):
        raise StudyError(f"{name}: 'variants' names a variant twice")
    stop, step = _number(name, doc, "stop"), _number(name, doc, "step")
    timeout = _number(name, doc, "timeout") if "timeout" in doc else DEFAULT_TIMEOUT
    for key, v in (("stop", stop), ("step", step), ("timeout", timeout)):
        if v <= 0:
            raise StudyError(f"{name}: '{key}' = {v:g} is not positive")
    n = round(stop / step)
    if abs(n * step - stop) > 1e-9 * max(1.0, stop):  # the master's t_k = k h hits stop
        raise StudyError(f"{name}: stop {stop:g} is not a whole number of steps {step:g}")
    samples, seed = doc["samples"], doc["seed"]
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
        raise StudyError(f"{name}: 'samples' = {samples!r} must be an integer >= 0")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise StudyError(f"{name}: 'seed' = {seed!r} must be an integer >= 0")
    batch = doc.get("batch")
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int)
                              or batch < 1):
        raise StudyError(f"{name}: 'batch' = {batch!r} must be an integer >= 1")
    study = Study(path, hashlib.sha256(raw).hexdigest(), ssp, list(variants), stop, step,
                  samples, seed, timeout, batch)
    study.fixed = _table(name, doc, "set")
    sample = _table(name, doc, "sample")
    study.sampled = {k: parse_dist(f'{name}: [sample."{k}"]', v) for k, v in sample.items()}
    if "target" in doc:
        study.target = parse_target(f"{name}: [target]", doc["target"], parse_dist, StudyError)
    cases = doc.get("case", [])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        raise StudyError(f"{name}: 'case' must be an array of tables ([[case]])")
    study.cases = [_scalars(f"{name}: [[case]] {k + 1}", c) for k, c in enumerate(cases)]
    _check_overlap(name, study)
    study.replace = _replacements(name, path.parent, doc.get("replace", {}), study.variants)
    study.isolate = _isolate(name, doc.get("isolate"))
    if "call_timeout" in doc:
        study.call_timeout = _number(name, doc, "call_timeout")
        if not 0 < study.call_timeout < timeout:
            raise StudyError(f"{name}: 'call_timeout' = {study.call_timeout:g} must be "
                             f"positive and below 'timeout' ({timeout:g})")
    if study.n_cases == 0:
        raise StudyError(f"{name}: no case to run (samples = 0 and no [[case]])")
    return study


def _replacements(name: str, folder: Path, table: Any, variants: list[str]
                  ) -> dict[str, dict[str, str]]:
    """[replace]: component = file for every variant, [replace.<variant>] for one; files
    relative to the study file, checked against the FMUs in check_study."""
    if not isinstance(table, dict):
        raise StudyError(f"{name}: 'replace' must be a table (component = \"file.fmu\")")
    common = {k: v for k, v in table.items() if not isinstance(v, dict)}
    out = {v: dict(common) for v in variants}
    for key, value in table.items():
        if isinstance(value, dict):
            if key not in variants:
                raise StudyError(f"{name}: [replace.{key}]: '{key}' is not one of the "
                                 f"variants ({', '.join(variants)})")
            out[key].update(value)
    for variant, comps in out.items():
        for comp, file in comps.items():
            if not isinstance(file, str) or not file:
                raise StudyError(f"{name}: replace {comp} ({variant}): {file!r} is not a file "
                                 "name")
            comps[comp] = str((folder / file).resolve())
    return {v: c for v, c in out.items() if c}


def _isolate(name: str, value: Any) -> Any:
    ok = (value is None or isinstance(value, (bool, str))
          or (isinstance(value, list) and all(isinstance(x, str) for x in value)))
    if not ok:
        raise StudyError(f"{name}: 'isolate' = {value!r}: true, false, \"all\", \"replaced\" "
                         "or a list of component names")
    return value or None


def _table(name: str, doc: dict, key: str) -> dict:
    t = doc.get(key, {})
    if not isinstance(t, dict):
        raise StudyError(f"{name}: '{key}' must be a table")
    return _scalars(f"{name}: [{key}]", t) if key == "set" else t


def _scalars(where: str, table: dict) -> dict:
    for k, v in table.items():
        if not isinstance(v, (int, float, str, bool)):
            raise StudyError(f"{where}: '{k}' = {v!r} is not a number, string or boolean")
        if isinstance(v, float) and not math.isfinite(v):
            raise StudyError(f"{where}: '{k}' = {v!r} is not finite")
    return dict(table)


def _check_twins(study: Study, comps: dict) -> None:
    """No case sets both an Enumeration and its Integer twin (modes.py): one setting twice."""
    common = [*study.fixed, *study.sampled, *(study.target.keys() if study.target else [])]
    for n, keys in enumerate([common] + [common + list(c) for c in study.cases]):
        for key in keys:
            comp = component_of(comps, key)
            other = twin(comps[comp], key[len(comp) + 1:]) if comp else None
            if other is not None and f"{comp}.{other}" in keys and key.endswith("_code"):
                where = "the study" if n == 0 else f"[[case]] {n}"
                raise StudyError(f"{study.path.name}: {where} sets both '{key}' and "
                                 f"'{comp}.{other}', one setting (the Integer twin of the "
                                 "Enumeration): give one of them")


def _check_overlap(name: str, study: Study) -> None:
    """A variable is either set, sampled or generated: two sources would silently disagree."""
    sources = [("set", list(study.fixed)), ("sample", list(study.sampled)),
               ("target", study.target.keys() if study.target else [])]
    seen: dict[str, str] = {}
    for src, keys in sources:
        for k in keys:
            if k in seen:
                raise StudyError(f"{name}: '{k}' is both in [{seen[k]}] and [{src}]")
            seen[k] = src


def check_study(study: Study) -> None:
    """Checks every name and value against the FMUs of every variant, and that every case's
    target is a physical body, before anything runs."""
    name = study.path.name
    if not study.ssp.is_file():
        raise StudyError(f"{name}: ssp '{study.ssp}' is not a file (a relative ssp is taken "
                         "from the study file's folder; without ssp the study runs "
                         f"{DIST_DIR / 'freefloat.ssp'})")
    checks: list[tuple[str, Any, str]] = []
    checks += [(k, v, f'{name}: [set] "{k}"') for k, v in study.fixed.items()]
    for k, d in study.sampled.items():
        checks += [(k, v, f'{name}: [sample."{k}"]') for v in d.examples()]
    if study.target is not None:
        checks += [(k, 1.0, f"{name}: [target] writes '{k}'") for k in study.target.keys()]
    for n, c in enumerate(study.cases):
        checks += [(k, v, f'{name}: [[case]] {n + 1} "{k}"') for k, v in c.items()]
    with SspArchive(study.ssp) as archive:
        for variant in study.variants:
            try:
                comps = bind_variant(archive, variant,
                                     replace=study.replace.get(variant)).components
                isolation(study.run_options(variant)["isolate"], list(comps),
                          list(study.replace.get(variant, ())), None)
            except FreeFloatError as e:
                raise StudyError(f"{name}: variants: {e}") from None
            for key, value, where in checks:
                try:
                    resolve_override(comps, key, value, f"{where} ({variant})")
                except ParameterError as e:
                    raise StudyError(str(e)) from None
            _check_twins(study, comps)
    for i in range(study.n_cases):
        _check_physical(study, i)


def _check_physical(study: Study, i: int) -> None:
    """A case's target (where it sets one) has positive mass and a positive definite inertia
    that satisfies the triangle inequality."""
    values = study.case(i)
    comp = study.target.component if study.target else "plant"
    where = f"{study.path.name}: case {i}"
    mass = values.get(f"{comp}.target.mass")
    if mass is not None and not (isinstance(mass, (int, float)) and mass > 0):
        raise StudyError(f"{where}: {comp}.target.mass = {mass!r} is not positive")
    keys = [f"{comp}.target.inertia[{k}]" for k in range(1, 7)]
    given = [k in values for k in keys]
    if any(given) and not all(given):
        missing = keys[given.index(False)]
        raise StudyError(f"{where}: sets part of the target inertia ({missing} missing: set "
                         "all six or none)")
    if all(given):
        problem = check_inertia([float(values[k]) for k in keys])
        if problem:
            raise StudyError(f"{where}: target inertia {problem}")
