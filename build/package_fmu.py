#!/usr/bin/env python3
"""Zip the files of one FMU into OUTPUT.fmu, deterministically and atomically.

    package_fmu.py --output dist/plant.fmu --model-identifier plant \
        binaries/linux64/plant.so=/abs/plant.so modelDescription.xml=/abs/md.xml ...
        sources/=/abs/stage/sources   (an ARCNAME ending in / takes a folder's files)

Entries are written in sorted order with a fixed timestamp (1980-01-01) and fixed permissions,
so the same inputs give the same bytes. The archive is written to a temporary file in the
output folder and renamed over OUTPUT, so that a concurrent build or a running test never sees
half an FMU. The modelIdentifier of modelDescription.xml must match the binary's name.
"""

import argparse
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

FIXED_TIME = (1980, 1, 1, 0, 0, 0)


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, help="the .fmu file to write")
    parser.add_argument("--model-identifier", required=True)
    parser.add_argument("entries", nargs="+", metavar="ARCNAME=PATH")
    args = parser.parse_args(argv)
    entries = {}
    for item in args.entries:
        arcname, sep, path = item.partition("=")
        if not sep or not arcname or not path:
            parser.error(f"entry '{item}' is not ARCNAME=PATH")
        if arcname.endswith("/"):  # a folder: every file under it
            if not os.path.isdir(path):
                parser.error(f"entry '{arcname}': no folder {path}")
            for folder, _, files in os.walk(path):
                for f in files:
                    full = os.path.join(folder, f)
                    entries[arcname + os.path.relpath(full, path).replace(os.sep, "/")] = full
            continue
        if not os.path.isfile(path):
            parser.error(f"entry '{arcname}': no file {path}")
        entries[arcname] = path
    return args, entries


def check_identifier(entries, identifier):
    md = entries.get("modelDescription.xml")
    if md is None:
        sys.exit("package_fmu: no modelDescription.xml entry")
    root = ET.parse(md).getroot()  # the plant's Model Exchange form has no CoSimulation
    cs = root.find("CoSimulation") if root.find("CoSimulation") is not None else \
        root.find("ModelExchange")
    found = None if cs is None else cs.get("modelIdentifier")
    if found != identifier:
        sys.exit(f"package_fmu: modelDescription.xml has modelIdentifier {found!r}, "
                 f"expected {identifier!r}")
    # FMI 2.0 names the platform linux64, FMI 3.0 x86_64-linux (DESIGN §19).
    if not any(f"binaries/{p}/{identifier}.so" in entries for p in ("linux64", "x86_64-linux")):
        sys.exit(f"package_fmu: no binaries/linux64/{identifier}.so "
                 f"(FMI 3.0: binaries/x86_64-linux/) entry")


def write_zip(output, entries):
    folder = os.path.dirname(os.path.abspath(output))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".fmu", dir=folder)
    try:
        with os.fdopen(fd, "wb") as raw, zipfile.ZipFile(raw, "w", zipfile.ZIP_DEFLATED) as zf:
            for arcname in sorted(entries):
                info = zipfile.ZipInfo(arcname, date_time=FIXED_TIME)
                info.compress_type = zipfile.ZIP_DEFLATED
                mode = 0o755 if arcname.endswith(".so") else 0o644
                info.external_attr = (0o100000 | mode) << 16
                with open(entries[arcname], "rb") as f:
                    zf.writestr(info, f.read())
        os.chmod(tmp, 0o644)
        os.replace(tmp, output)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv=None):
    args, entries = parse_args(argv)
    check_identifier(entries, args.model_identifier)
    write_zip(args.output, entries)
    return 0


if __name__ == "__main__":
    sys.exit(main())
