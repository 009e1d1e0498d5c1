"""Stage 1 of loading a run: open the archive safely.

An SSP or FMU comes from somewhere else: it is checked completely before a single byte is
written (unzip.py, whose safe_extract this module hands on), and XML is parsed without DTDs,
entity expansion or network access. Everything of a run that touches the archive's bytes
happens here (`open_variant`): the SSP's documents extracted (its FMUs are read from it when
a component runs one), the variant's .ssd and the .ssv sets it binds parsed and checked
against the SSP 1.0 schemas, and each component's FMU extracted (only what running needs)
with its modelDescription.xml checked. The next stage (ssp.py) reads the system description
from what this one hands on.
"""

from __future__ import annotations

import os
import posixpath
import shutil
import tempfile
import zipfile
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import fmpy
from lxml import etree

from freefloat.cosim.loading.unzip import entry_name, safe_extract
from freefloat.errors import ArchiveError, SspError

MAX_XML_BYTES = 64 << 20


_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                          dtd_validation=False, huge_tree=False)


def parse_xml(path: str | os.PathLike, what: str | None = None) -> etree._ElementTree:
    """Parses an untrusted XML file; documents with a DTD (hence entities) are rejected.

    Parameters:
        path: the file.
        what: how to name the file in errors (default: its name).
    """
    path = Path(path)
    what = what or path.name
    if path.stat().st_size > MAX_XML_BYTES:
        raise SspError(f"{what}: larger than {MAX_XML_BYTES} bytes")
    data = path.read_bytes()
    # SSP and FMI files never need a DTD; refusing it rules out entity expansion attacks.
    if b"<!DOCTYPE" in data or b"<!ENTITY" in data:
        raise SspError(f"{what}: contains a DTD or entity declaration, which is not allowed")
    try:
        tree = etree.fromstring(data, _PARSER).getroottree()
    except etree.XMLSyntaxError as e:
        raise SspError(f"{what}: not well-formed XML: {e}") from None
    if tree.docinfo.doctype or tree.docinfo.internalDTD is not None:
        raise SspError(f"{what}: contains a DTD, which is not allowed")
    return tree


_SCHEMAS: dict[tuple[str, str], etree.XMLSchema] = {}


def validate(tree: etree._ElementTree, schema_file: str, what: str) -> None:
    """Validates against one of the SSP 1.0 schemas that fmpy ships (e.g.
    'SystemStructureDescription.xsd'), or those of SSP 2.0 (ssp2_schema/, the standard's) for
    a document of version 2.0; raises SspError naming the file, line and problem."""
    version = "2.0" if tree.getroot().get("version") == "2.0" else "1.0"
    if (version, schema_file) not in _SCHEMAS:
        import fmpy.ssp.ssd as fssd
        schema_dir = (Path(__file__).parent / "ssp2_schema" if version == "2.0"
                      else Path(fssd.__file__).parent / "schema")
        _SCHEMAS[version, schema_file] = etree.XMLSchema(etree.parse(str(schema_dir /
                                                                         schema_file)))
    schema = _SCHEMAS[version, schema_file]
    if not schema.validate(tree):
        err = schema.error_log[0]
        raise SspError(f"{what}:{err.line}: not valid SSP {version} ({schema_file}): "
                       f"{err.message}")


DEFAULT_SSD = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
_SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}


def is_fmu(rel: str) -> bool:
    """An archive entry that is an FMU (by its name, as SSP 1.0 §4 names components')."""
    return rel.lower().endswith(".fmu")


def remove_tree(root: Path) -> None:
    """root and what it holds removed, its subdirectories (one per FMU) side by side in
    threads: on some file systems each directory's removal waits on the disk (1-4 ms on ext4
    mounted with discard), and a run's extraction has three per FMU."""
    try:
        subdirs = [p for p in root.iterdir() if p.is_dir() and not p.is_symlink()]
    except OSError:
        subdirs = []
    if len(subdirs) > 1:
        with ThreadPoolExecutor(max_workers=min(8, len(subdirs))) as pool:
            list(pool.map(lambda d: shutil.rmtree(d, ignore_errors=True), subdirs))
    shutil.rmtree(root, ignore_errors=True)


class SspArchive:
    """An SSP archive extracted safely into a private temporary directory: every entry is
    checked, the documents (.ssd, .ssv, other resources) are written, the FMUs are not. An FMU
    is extracted from the archive when a component runs it (`extract_fmu`: only what running
    needs), so that a run writes neither the zip of each FMU nor the FMUs its variant does not
    use (an archive holds the FMUs of all its variants).

    With write_fmus, the FMUs are written too (a directory another tool reads, libcosim's).
    Use as a context manager; the directory is removed on exit."""

    def __init__(self, path: str | Path, workdir: str | Path | None = None,
                 write_fmus: bool = False) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise SspError(f"{self.path}: no such SSP file")
        self.dir = Path(tempfile.mkdtemp(prefix="freefloat-ssp-", dir=workdir))
        self.extracted: dict[str, OpenedFmu] = {}  # by source: the FMUs open_variant extracted
        try:
            safe_extract(self.path, self.dir, None if write_fmus else lambda r: not is_fmu(r))
            with zipfile.ZipFile(self.path) as zf:  # every entry checked: the names are safe
                #: normalized entry name -> its ZipInfo, for the FMUs (not written)
                self.fmus = {} if write_fmus else {
                    rel: i for i in zf.infolist()
                    if not i.is_dir() and is_fmu(rel := entry_name(self.path, i.filename))}
        except BaseException:
            shutil.rmtree(self.dir, ignore_errors=True)
            raise

    def __enter__(self) -> "SspArchive":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        remove_tree(self.dir)

    def variants(self) -> list[str]:
        """Names (without .ssd) of the system structures at the archive root."""
        return sorted(p.stem for p in self.dir.glob("*.ssd") if p.is_file())

    def file(self, rel: str, what: str) -> Path:
        """Path of an archive member named by a relative URI (an FMU: extract_fmu); raises
        naming `what`."""
        p = (self.dir / rel).resolve()
        if not p.is_relative_to(self.dir.resolve()) or not p.is_file():
            raise SspError(f"{what}: '{rel}' is not in the archive {self.path.name}")
        return p

    def extract_fmu(self, rel: str, what: str, dest: Path,
                    only: Callable[[str], bool] | None = None) -> list[Path]:
        """The FMU at rel (a relative URI) extracted into dest (as safe_extract does, `only`
        its filter) from the archive itself, not from a written copy; raises naming `what`
        when the archive has no file there."""
        key = posixpath.normpath(rel)
        if key not in self.fmus:  # not in the archive, or a file of another name: written
            return safe_extract(self.file(rel, what), dest, only)
        try:
            with zipfile.ZipFile(self.path) as zf:
                data = zf.read(self.fmus[key])
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError) as e:
            raise ArchiveError(f"{self.path.name}: entry '{rel}' is corrupt ({e})") from None
        return safe_extract(key, dest, only, member=data)

    def parameter_set(self, rel: str) -> etree._ElementTree:
        """An archive's .ssv, parsed without DTDs and checked against the SSP schema."""
        tree = parse_xml(self.file(rel, "parameter set"), rel)
        validate(tree, "SystemStructureParameterValues.xsd", rel)
        return tree


@dataclass
class OpenedFmu:
    source: str                  # archive-relative, e.g. resources/plant.fmu (or a user's file)
    unzipdir: Path               # what running needs of it, extracted
    platforms: tuple[str, ...] = ()   # binaries/<platform>/ folders of the zip (user FMUs)
    replaced: bool = False       # a user's FMU in place of the archive's (--replace)


@dataclass
class OpenedVariant:
    """What stage 1 hands on: the checked documents of one variant and its extracted FMUs."""
    archive: Path                # the .ssp file (fmpy's SSD reader names it)
    ssd: str                     # the variant's file name inside the archive
    tree: etree._ElementTree     # the .ssd, schema-valid
    sets: dict[str, etree._ElementTree] = field(default_factory=dict)   # .ssv by source
    set_lines: dict[str, str] = field(default_factory=dict)  # source -> where it is bound
    fmus: dict[str, OpenedFmu] = field(default_factory=dict)  # by component name


def needed_to_run(rel: str) -> bool:
    """What an importer needs of an FMU (FMI 2.0 §2.3): its model description, the binaries of
    this platform and its resources; not sources/, documentation/ or other platforms'
    binaries (most of a FreeFloat FMU's entries are its sources). An FMI 3.0 FMU's binaries
    are named by the platform tuple (x86_64-linux)."""
    return (rel == "modelDescription.xml" or rel.startswith(f"binaries/{fmpy.platform}/")
            or rel.startswith(f"binaries/{fmpy.platform_tuple}/")
            or rel.startswith("resources/"))


#: The variants of FreeFloat's archive by the law (or controller) they run: `--variant
#: gradient` is SystemStructure.ssd. An archive's own .ssd of that name comes first; an archive
#: of one variant (dist/variants/*.ssp: that variant as its SystemStructure.ssd) has none.
ALIASES = {"none": "NoAdaptation", "gradient": "SystemStructure", "composite": "Composite",
           "composite_filtered": "CompositeFiltered", "gj": "GeneralizedJacobian"}


def variant_file(archive: SspArchive, variant: str | None) -> str:
    """The .ssd file name of a variant (default SystemStructure.ssd), an alias of ALIASES
    resolved; raises listing them (or saying that the file is an FMU, not an archive)."""
    name = variant or DEFAULT_SSD
    if not name.endswith(".ssd"):
        name += ".ssd"
    there = archive.variants()
    aliases = {a: v for a, v in ALIASES.items() if v in there} if len(there) > 1 else {}
    if not (archive.dir / name).is_file() and variant in aliases:
        name = aliases[variant] + ".ssd"
    # Only the archive's root-level files: a name with a path could reach outside it.
    if "/" in name or "\\" in name or not (archive.dir / name).is_file():
        if not there and (archive.dir / "modelDescription.xml").is_file():
            raise SspError(f"{archive.path.name}: this is an FMU, not an SSP archive (run an "
                           "archive such as dist/freefloat.ssp, or this FMU in one with "
                           f"--replace COMPONENT={archive.path})")
        laws = ", ".join(f"{a} ({v})" for a, v in aliases.items())
        raise SspError(f"{archive.path.name}: no variant '{name}' (available: "
                       f"{', '.join(there) or 'none'}" + (f"; by law: {laws}" if laws else "")
                       + ")")
    return name


def open_variant(archive: SspArchive, variant: str | None = None,
                 fmus: bool = True) -> OpenedVariant:
    """Stage 1: the checked .ssd of a variant, the .ssv sets it binds and (with fmus) each FMU
    component's FMU extracted with its model description checked for DTDs.

    Parameters:
        archive: the extracted archive.
        variant: the .ssd name, with or without the suffix (default SystemStructure).
        fmus: also extract the components' FMUs (binding needs them; reading the system
            description alone does not).
    """
    name = variant_file(archive, variant)
    tree = parse_xml(archive.dir / name, name)
    validate(tree, "SystemStructureDescription.xsd", name)
    opened = OpenedVariant(archive.path, name, tree)
    for pb in tree.getroot().iter(f"{{{_SSD_NS['ssd']}}}ParameterBinding"):
        src = pb.get("source")
        if src is None or src in opened.sets:
            continue
        owner = pb.getparent().getparent().get("name")
        path = archive.file(src, f"{name}:{pb.sourceline}: parameter binding of '{owner}'")
        opened.sets[src] = parse_xml(path, src)
        validate(opened.sets[src], "SystemStructureParameterValues.xsd", src)
    if fmus:
        comps = tree.getroot().findall("ssd:System/ssd:Elements/ssd:Component", _SSD_NS)
        todo = [(k, c) for k, c in enumerate(comps)
                if c.get("type", FMU_TYPE) == FMU_TYPE and c.get("name") not in opened.fmus]
        # An FMU this archive extracted for an earlier run (the start's probe, cli/start.py)
        # serves again, once per variant: two components of one FMU keep a directory each.
        kept = dict(archive.extracted)
        again = {c.get("name"): kept.pop(c.get("source"), None) for _, c in todo}
        # In threads: inflating the binaries (zlib) releases the GIL, and it is most of the
        # time a run takes to load. Each FMU gets a directory of its own; the first error
        # (in the SSD's order) is raised.
        with ThreadPoolExecutor(max_workers=min(4, len(todo) or 1)) as pool:
            done = [again[c.get("name")] or pool.submit(_open_fmu, archive, name, k, c)
                    for k, c in todo]
        for (_, c), f in zip(todo, done):
            opened.fmus[c.get("name")] = f if isinstance(f, OpenedFmu) else f.result()
            archive.extracted.setdefault(c.get("source"), opened.fmus[c.get("name")])
    return opened


def _open_fmu(archive: SspArchive, ssd: str, k: int, comp: etree._Element) -> OpenedFmu:
    name, source = comp.get("name"), comp.get("source")
    # A fresh directory per component, not one named after it: the name is the archive's text
    # ('../..' would land outside) and the archive may hold a directory of that name.
    unzip = Path(tempfile.mkdtemp(prefix=f"fmu{k}-", dir=archive.dir))
    archive.extract_fmu(source or "", f"{ssd}: component '{name}'", unzip, needed_to_run)
    md_file = unzip / "modelDescription.xml"
    if not md_file.is_file():
        raise SspError(f"{source}: no modelDescription.xml (component '{name}')")
    parse_xml(md_file, f"{source}/modelDescription.xml")  # rejects DTDs before fmpy reads it
    return OpenedFmu(source, unzip)


def open_user_fmu(archive: SspArchive, component: str, path: str | Path) -> OpenedFmu:
    """Stage 1 for a user's FMU that replaces `component` (--replace): the file checked and
    extracted like the archive's own FMUs (every entry checked before a byte is written, only
    what running needs, the model description without DTDs) into the run's extraction
    directory, with the platforms its binaries are for.

    Parameters:
        archive: the run's extracted archive (the FMU goes below its directory).
        component: the component it replaces, for messages.
        path: the .fmu file.
    """
    path = Path(path)
    what = f"--replace {component}={path}"
    if not path.is_file():
        raise SspError(f"{what}: no such file")
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
    except (zipfile.BadZipFile, OSError) as e:
        raise ArchiveError(f"{what}: not a readable FMU (zip) file ({e})") from None
    platforms = tuple(sorted({n.split("/")[1] for n in names
                              if n.startswith("binaries/") and n.count("/") >= 2
                              and n.split("/")[1] and n.split("/")[2]}))
    unzip = Path(tempfile.mkdtemp(prefix="user-fmu-", dir=archive.dir))
    safe_extract(path, unzip, needed_to_run)
    md_file = unzip / "modelDescription.xml"
    if not md_file.is_file():
        raise SspError(f"{what}: no modelDescription.xml in the FMU")
    parse_xml(md_file, f"{path.name}/modelDescription.xml")
    return OpenedFmu(str(path), unzip, platforms, replaced=True)
