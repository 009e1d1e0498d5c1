"""An FMU of dist/ with other start values: a robot's numbers, for the shipped binaries.

The FMUs read ``resources/parameters.txt`` at ``fmi2Instantiate`` (fmu/common,
``parameter_file.hpp``): start values of Real parameters (and inputs) and of Integer parameters
(a robot's tree: ``robot.joint[i].parent``, ``robot.ee.joint``) that replace those compiled in,
checked against the binary's own variable table (its GUID), and folded into the FMU's GUID.
This module writes that file and the ``modelDescription.xml`` that goes with it: the binary's
own description with those start values and the derived GUID, every other byte unchanged (and
its ``documentation/index.html`` with the same start values and GUID). For a robot of n joints
the description is the one the build wrote for n (``dist/descriptions/<fmu>/<n>/``, by the same
generator from the same variable table as the FMU's own), and the file's ``joints n`` line
makes the binary build that table at instantiation. An FMI 3.0 FMU (dist/fmi3/) is written the
same way (DESIGN §19): the same parameter file, naming the table of its FMI 2.0 form (the
binary checks it against that table), its description the build's for n
(``dist/fmi3/descriptions/<fmu>/<n>/``, the arrays of dimension n), each array's start values
replaced element by element, and its instantiationToken derived from the description's as the
GUID is. Two
functions here mirror the C++ on purpose (a deliberate second copy, tested against the binaries):
:func:`format_real` (``std::to_chars``, how the description prints a double) and
:func:`effective_guid` (``effectiveGuid``).
"""

from __future__ import annotations

import html
import math
import os
import re
import zipfile
from decimal import Decimal
from pathlib import Path

from freefloat.cosim.loading.archive import parse_xml, safe_extract
from freefloat.errors import FreeFloatError

PARAMETER_FILE = "resources/parameters.txt"
DOCUMENTATION = "documentation/index.html"
_BASIS = 0xCBF29CE484222325
_PRIME = 0x100000001B3
_MASK = (1 << 64) - 1


def fnv1a(data: bytes, h: int = _BASIS) -> int:
    """FNV-1a, 64 bit (fmu/common table.cpp)."""
    for byte in data:
        h = ((h ^ byte) * _PRIME) & _MASK
    return h


def guid_of_text(text: bytes) -> str:
    """The C++ ``guidOfText``: two FNV-1a hashes formatted as a GUID."""
    a = fnv1a(text)
    b = fnv1a(text, a ^ 0x9E3779B97F4A7C15)
    return (f"{{{a >> 32:08x}-{(a >> 16) & 0xFFFF:04x}-{a & 0xFFFF:04x}-{b >> 48:04x}-"
            f"{b & 0xFFFFFFFFFFFF:012x}}}")


def effective_guid(table_guid: str, file_text: bytes) -> str:
    """The GUID of a binary whose table GUID is ``table_guid`` with this parameter file."""
    return guid_of_text(b"FreeFloat parameters GUID 1\n" + table_guid.encode() + b"\n" + file_text)


def format_real(x: float) -> str:
    """``std::to_chars(double)``: the shortest digits that read back exactly, in fixed or
    scientific notation, whichever is shorter (fixed on a tie); exponents of 2 digits or more."""
    if not math.isfinite(x):
        raise ValueError(f"{x} is not finite")
    if x == 0:
        return "-0" if math.copysign(1.0, x) < 0 else "0"
    sign, digits, exp = Decimal(repr(x)).normalize().as_tuple()
    text = "".join(map(str, digits))
    e10 = exp + len(text) - 1  # exponent of the first digit
    mantissa = text[0] + ("." + text[1:] if len(text) > 1 else "")
    sci = f"{mantissa}e{'+' if e10 >= 0 else '-'}{abs(e10):02d}"
    if exp >= 0:
        fixed = text + "0" * exp
    elif e10 >= 0:
        fixed = text[:e10 + 1] + "." + text[e10 + 1:]
    else:
        fixed = "0." + "0" * (-e10 - 1) + text
    return ("-" if sign else "") + (fixed if len(fixed) <= len(sci) else sci)


def format_integer(name: str, x: float) -> str:
    """An Integer variable's value as the file and the description print it (an integer
    literal, ``std::to_string``); FreeFloatError naming ``name`` if ``x`` is not an integer."""
    if isinstance(x, bool) or not float(x).is_integer() or abs(x) >= 2**31:
        raise FreeFloatError(f"{name}: value {x!r} of an Integer variable is not an integer "
                             "(32 bit)")
    return str(int(x))


def parameter_file(model: str, table_guid: str, values: dict[str, float],
                   joints: int | None = None, integers: frozenset[str] = frozenset()) -> bytes:
    """The text of resources/parameters.txt (format: fmu/common/src/parameter_file.hpp); the
    names in ``integers`` are Integer variables (their values written as integer literals)."""
    lines = ["FreeFloat parameters 1", f"model {model}"]
    if joints is not None:
        lines.append(f"joints {joints}")
    lines += [f"table {table_guid}", f"count {len(values)}"]
    lines += [f"{name} {format_integer(name, v) if name in integers else format_real(float(v))}"
              for name, v in values.items()]
    body = ("\n".join(lines) + "\n").encode()
    return body + f"end {fnv1a(body):016x}\n".encode()


# FMI 2.0: a Real or Integer variable's start (group 2 the name, 3 the type, 4 the start).
_VARIABLE = re.compile(r'(<ScalarVariable\s+name="([^"]*)"[^>]*>\s*<(Real|Integer)\b[^>]*?'
                       r'\sstart=")([^"]*)(")')
# FMI 3.0: a Float64 or Int32 variable's start, of a scalar (the tag ends "/>") or of an array
# (">", then its <Dimension>: the start is the elements' values, space separated).
_VARIABLE3 = re.compile(r'(<(Float64|Int32)\s+name="([^"]*)"[^>]*?\sstart=")([^"]*)'
                        r'("[^>]*?(/?)>)')
_INTEGER_TYPES = ("Integer", "Int32")
# The GUID (FMI 2.0) or the instantiationToken (FMI 3.0).
_GUID = re.compile(r'(\s(?:guid|instantiationToken)=")(\{[0-9a-f-]+\})(")')


def _description(xml: bytes, values: dict[str, float], what: str, joints: int | None,
                 table_guid: str | None = None) -> tuple[bytes, str, bytes]:
    """(new modelDescription.xml, table GUID, parameter file) for an FMU's description; for an
    FMI 3.0 one, ``table_guid`` is its FMI 2.0 form's (which the parameter file names)."""
    text = xml.decode("utf-8")
    guid = _GUID.search(text)
    model = re.search(r'<CoSimulation\s+modelIdentifier="([^"]+)"', text)
    if guid is None or model is None:
        raise FreeFloatError(f"{what}: modelDescription.xml has no guid or modelIdentifier")
    fmi3 = 'fmiVersion="3.0"' in text
    if fmi3 and table_guid is None:
        raise FreeFloatError(f"{what}: an FMI 3.0 FMU needs the GUID of its FMI 2.0 table")
    integers = _integer_names(text, fmi3)
    try:
        pfile = parameter_file(model.group(1), table_guid if fmi3 else guid.group(2), values,
                               joints, integers)
    except FreeFloatError as e:
        raise FreeFloatError(f"{what}: {e}") from None
    left = set(values)

    def value(name: str, integer: bool) -> str:
        return format_integer(name, values[name]) if integer else format_real(float(values[name]))

    def start(m: re.Match) -> str:
        name = m.group(2)
        if name not in values:
            return m.group(0)
        left.discard(name)
        return m.group(1) + value(name, m.group(3) in _INTEGER_TYPES) + m.group(5)

    def start3(m: re.Match) -> str:
        name, parts = m.group(3), m.group(4).split(" ")
        names = [name] if m.group(6) else [f"{name}[{k}]" for k in range(1, len(parts) + 1)]
        if not left.intersection(names):
            return m.group(0)
        left.difference_update(names)
        integer = m.group(2) in _INTEGER_TYPES
        parts = [value(n, integer) if n in values else p for n, p in zip(names, parts)]
        return m.group(1) + " ".join(parts) + m.group(5)
    text = _VARIABLE3.sub(start3, text) if fmi3 else _VARIABLE.sub(start, text)
    if left:
        raise FreeFloatError(f"{what}: no Real parameter or input, nor Integer parameter, "
                             f"'{sorted(left)[0]}' with a start value "
                             f"(of {len(left)} names not found)")
    text = _GUID.sub(lambda m: m.group(1) + effective_guid(guid.group(2), pfile) + m.group(3),
                     text, count=1)
    return text.encode("utf-8"), table_guid if fmi3 else guid.group(2), pfile


def _integer_names(text: str, fmi3: bool) -> frozenset[str]:
    """The names of a description's Integer (FMI 3.0: Int32) variables with a start value,
    arrays element by element (name[k])."""
    names = set()
    for m in (_VARIABLE3 if fmi3 else _VARIABLE).finditer(text):
        if m.group(2 if fmi3 else 3) not in _INTEGER_TYPES:
            continue
        if not fmi3 or m.group(6):
            names.add(m.group(3 if fmi3 else 2))
        else:
            names.update(f"{m.group(3)}[{k}]" for k in range(1, len(m.group(4).split()) + 1))
    return frozenset(names)


_ROW = re.compile(r"(<tr><td><code>)([^<]+)(</code></td>(?:<td>[^<]*</td>){4}<td>)([^<]*)(</td>)")
_ARRAY_ROW = re.compile(r"(.*)\[(\d+)\.\.(\d+)\]")


def _documentation(text: str, values: dict[str, float], guid: str) -> str:
    """documentation/index.html with the same start values and GUID as the description: its
    tables have one row per scalar or array run ("q0[1..7]", the starts comma-separated)."""
    def row(m: re.Match) -> str:
        name, starts = html.unescape(m.group(2)), m.group(4)
        run = _ARRAY_ROW.fullmatch(name)
        names = ([f"{run.group(1)}[{k}]" for k in range(int(run.group(2)), int(run.group(3)) + 1)]
                 if run else [name])
        parts = starts.split(", ")
        if not starts or len(parts) != len(names) or not any(n in values for n in names):
            return m.group(0)
        integer = "<td>Integer</td>" in m.group(3)
        parts = [(format_integer(n, values[n]) if integer else format_real(float(values[n])))
                 if n in values else p for n, p in zip(names, parts)]
        return m.group(1) + m.group(2) + m.group(3) + ", ".join(parts) + m.group(5)
    text = _ROW.sub(row, text)
    return re.sub(r"GUID <code>\{[0-9a-f-]+\}</code>", f"GUID <code>{guid}</code>", text, count=1)


def write_fmu(source: str | os.PathLike, target: str | os.PathLike,
              values: dict[str, float], joints: int | None = None,
              descriptions: str | os.PathLike | None = None,
              extra: dict[str, bytes] | None = None, table_guid: str | None = None) -> str:
    """Writes a copy of the FMU ``source`` to ``target`` with the start values ``values``.

    Parameters:
        source: an FMU of dist/ (its description is the binary's own: no parameters.txt yet).
        target: the FMU to write (replaced if it exists).
        values: Real parameter (or input) or Integer parameter name -> start value; every
            name must be one of the FMU with a start value (an Integer's an integer).
        joints: for a robot FMU, the arm's joint count: its description is then
            ``descriptions/<fmu>/<joints>/`` (modelDescription.xml and
            documentation/index.html), the table the binary builds for that count.
        extra: more files of the archive (name -> bytes) that the binary does not read, e.g.
            the plant's resources/drawing.json for the replay.
        table_guid: for an FMI 3.0 FMU (of dist/fmi3/), the GUID of its FMI 2.0 form's table
            for the same joint count (:func:`fmi2_guid`): the parameter file names that table,
            and the documentation shows the FMI 2.0 form's GUID, as the build's does.

    Returns the new GUID (FMI 3.0: instantiationToken). Raises FreeFloatError naming the FMU
    and the variable.
    """
    source, target = Path(source), Path(target)
    with zipfile.ZipFile(source) as zin:
        names = zin.namelist()
        if PARAMETER_FILE in names:
            raise FreeFloatError(f"{source.name}: already has {PARAMETER_FILE}")
        xml = zin.read("modelDescription.xml")
        doc = zin.read(DOCUMENTATION) if DOCUMENTATION in names else None
        if joints is not None:
            xml, doc = _described(source, joints, descriptions)
        xml, table, pfile = _description(xml, values, source.name, joints, table_guid)
        guid = _GUID.search(xml.decode("utf-8")).group(2)
        if table_guid is not None:  # FMI 3.0: the documentation is the FMI 2.0 form's
            guid = effective_guid(table, pfile)
        replaced = {"modelDescription.xml": xml}
        if doc is not None:
            replaced[DOCUMENTATION] = _documentation(doc.decode("utf-8"), values,
                                                     guid).encode("utf-8")
        tmp = target.with_name(target.name + ".tmp")
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
            for info in zin.infolist():
                data = replaced.get(info.filename)
                zout.writestr(info, zin.read(info) if data is None else data,
                              compress_type=zipfile.ZIP_DEFLATED)
            zout.writestr(zipfile.ZipInfo(PARAMETER_FILE, date_time=(2026, 1, 1, 0, 0, 0)),
                          pfile, compress_type=zipfile.ZIP_DEFLATED)
            for name, data in (extra or {}).items():
                zout.writestr(zipfile.ZipInfo(name, date_time=(2026, 1, 1, 0, 0, 0)), data,
                              compress_type=zipfile.ZIP_DEFLATED)
    os.replace(tmp, target)
    _check(target)
    return parse_xml_guid(target)


def _described(source: Path, joints: int, descriptions: str | os.PathLike | None
               ) -> tuple[bytes, bytes]:
    """modelDescription.xml and documentation/index.html the build wrote for ``joints``."""
    if descriptions is None:
        raise FreeFloatError(f"{source.name}: a joint count needs the build's descriptions/")
    folder = Path(descriptions) / source.stem / str(joints)
    try:
        return ((folder / "modelDescription.xml").read_bytes(),
                (folder / DOCUMENTATION).read_bytes())
    except FileNotFoundError:
        raise FreeFloatError(f"{folder}: no description of {source.stem} for {joints} joints "
                             "(the build writes 6 to 24: make build)") from None


def fmi2_guid(dist: str | os.PathLike, name: str, joints: int | None = None) -> str:
    """The GUID of FMU ``name``'s FMI 2.0 table in ``dist`` (for a joint count, of the build's
    description for it): the table the parameter file of its FMI 3.0 form names."""
    if joints is None:
        return parse_xml_guid(Path(dist) / f"{name}.fmu")
    folder = Path(dist) / "descriptions" / name / str(joints)
    try:
        m = _GUID.search((folder / "modelDescription.xml").read_text("utf-8"))
    except FileNotFoundError:
        raise FreeFloatError(f"{folder}: no description of {name} for {joints} joints "
                             "(the build writes 6 to 24: make build)") from None
    if m is None:
        raise FreeFloatError(f"{folder}/modelDescription.xml: no guid")
    return m.group(2)


def start_values(fmu: str | os.PathLike, name: str):
    """Start values (a numpy array) of the scalar ``name`` or of the array name[1..n] of an
    FMU, from its modelDescription.xml."""
    import fmpy
    import numpy as np
    md = fmpy.read_model_description(str(fmu), validate=False)
    return np.array([float(v.start) for v in md.modelVariables
                     if v.name == name or (v.name.startswith(name + "[")
                                           and v.name[len(name) + 1:-1].isdigit())])


def parse_xml_guid(fmu: Path) -> str:
    with zipfile.ZipFile(fmu) as z:
        text = z.read("modelDescription.xml").decode()
    return _GUID.search(text).group(2)


def _check(fmu: Path) -> None:
    """The written FMU passes the checks of an untrusted one (safe extraction, XML parse)."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        safe_extract(fmu, d, only=lambda rel: rel == "modelDescription.xml")
        parse_xml(Path(d) / "modelDescription.xml", f"{fmu.name}: modelDescription.xml")
