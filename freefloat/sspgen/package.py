"""Zip the SSP sources (written by writer.py) and the FMUs into dist/freefloat.ssp, atomically.

    python -m freefloat.sspgen.package --output dist/freefloat.ssp --sources DIR FMU...
    python -m freefloat.sspgen.package --variants-dir dist/variants --sources DIR FMU...

Layout: the .ssd variants at the root, resources/<name>.fmu and resources/<set>.ssv. Every
component source and parameter-binding source that an .ssd names must be in the archive,
otherwise nothing is written. Entries are sorted with a fixed timestamp, so the same inputs
give the same bytes; FMUs are stored (they are zips already), XML is deflated. The archive is
written to a temporary file beside OUTPUT and renamed over it, so that a concurrent build or a
running test never sees half an archive. Standard library only (runs with any Python 3).

With --variants-dir, one archive per variant, <Variant>.ssp (DESIGN §12), for importers that
read only SystemStructure.ssd (Ecos, fmpy's simulate_ssp): that variant's .ssd as
SystemStructure.ssd and only the FMUs and parameter sets it names; archives of variants no
longer there are removed.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

from freefloat.errors import PackageError

FIXED_TIME = (1980, 1, 1, 0, 0, 0)
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def entries(sources: str, fmus: list[str]) -> dict[str, str]:
    """Archive name -> file of every .ssd and .ssv in `sources` and of every FMU."""
    out = {}
    for name in sorted(os.listdir(sources)):
        if name.endswith(".ssd"):
            out[name] = os.path.join(sources, name)
    res = os.path.join(sources, "resources")
    for name in sorted(os.listdir(res)):
        if name.endswith(".ssv"):
            out[f"resources/{name}"] = os.path.join(res, name)
    for fmu in fmus:
        out[f"resources/{os.path.basename(fmu)}"] = fmu
    return out


def one_variant(files: dict[str, str], variant: str) -> dict[str, str]:
    """The entries of the archive of one variant: its .ssd as SystemStructure.ssd and the
    resources it names."""
    ssd = files.get(f"{variant}.ssd")
    if ssd is None:
        raise PackageError(f"no variant '{variant}' (no {variant}.ssd among "
                           f"{sorted(n for n in files if n.endswith('.ssd'))})")
    out = {"SystemStructure.ssd": ssd}
    root = ET.parse(ssd).getroot()
    for tag in ("Component", "ParameterBinding"):
        for el in root.iter(SSD + tag):
            src = el.get("source")
            if src is not None and src in files:
                out[src] = files[src]
    return out


def check_references(files: dict[str, str]) -> None:
    """Every component and parameter-binding source an .ssd names is among the entries."""
    for name, path in files.items():
        if not name.endswith(".ssd"):
            continue
        root = ET.parse(path).getroot()
        for tag in ("Component", "ParameterBinding"):
            for el in root.iter(SSD + tag):
                src = el.get("source")
                if src is not None and src not in files:
                    raise PackageError(f"{name}: {tag} source '{src}' is not among the "
                                       "archive's entries")


def write_zip(output: str, files: dict[str, str]) -> None:
    """The archive of `files`, deterministic, written beside `output` and renamed over it."""
    folder = os.path.dirname(os.path.abspath(output))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".ssp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as raw, zipfile.ZipFile(raw, "w") as zf:
            for arcname in sorted(files):
                info = zipfile.ZipInfo(arcname, date_time=FIXED_TIME)
                info.external_attr = 0o644 << 16
                info.compress_type = (zipfile.ZIP_STORED if arcname.endswith(".fmu")
                                      else zipfile.ZIP_DEFLATED)
                with open(files[arcname], "rb") as f:
                    zf.writestr(info, f.read())
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; the archive is for everyone to read
        os.replace(tmp, output)
    except BaseException:
        os.unlink(tmp)
        raise


def write_variants(folder: str, files: dict[str, str]) -> None:
    """<folder>/<Variant>.ssp for each .ssd of `files`; archives of variants gone are removed."""
    variants = [n[:-4] for n in files if n.endswith(".ssd")]
    os.makedirs(folder, exist_ok=True)
    for stale in os.listdir(folder):  # a variant the table no longer has
        if stale.endswith(".ssp") and stale[:-4] not in variants:
            os.unlink(os.path.join(folder, stale))
    for v in variants:
        write_zip(os.path.join(folder, f"{v}.ssp"), one_variant(files, v))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    out = parser.add_mutually_exclusive_group(required=True)
    out.add_argument("--output", help="the archive of every variant")
    out.add_argument("--variants-dir", help="write <dir>/<Variant>.ssp for each .ssd")
    parser.add_argument("--sources", required=True, help="folder with the .ssd and resources/")
    parser.add_argument("fmus", nargs="+", help="the .fmu files to include")
    args = parser.parse_args(argv)
    for fmu in args.fmus:
        if not os.path.isfile(fmu):
            parser.error(f"no FMU {fmu}")
    try:
        files = entries(args.sources, args.fmus)
        check_references(files)
        if args.output:
            write_zip(args.output, files)
        else:
            write_variants(args.variants_dir, files)
    except PackageError as e:
        print(f"freefloat.sspgen.package: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
