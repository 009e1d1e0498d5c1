#!/usr/bin/env python3
"""Zip the SSP sources (written by generate.py) and the FMUs into dist/freefloat.ssp, atomically.

    package_ssp.py --output dist/freefloat.ssp --sources ssp/ FMU...

Layout: the .ssd variants at the root, resources/<name>.fmu and resources/<set>.ssv. Every
component source and parameter-binding source that an .ssd names must be in the archive,
otherwise nothing is written. Entries are sorted with a fixed timestamp, so the same inputs
give the same bytes; FMUs are stored (they are zips already), XML is deflated. The archive is
written to a temporary file beside OUTPUT and renamed over it, so that a concurrent build or a
running test never sees half an archive. Standard library only (runs with any Python 3).
"""

import argparse
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

FIXED_TIME = (1980, 1, 1, 0, 0, 0)
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def entries(sources, fmus):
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


def check_references(files):
    for name, path in files.items():
        if not name.endswith(".ssd"):
            continue
        root = ET.parse(path).getroot()
        for tag in ("Component", "ParameterBinding"):
            for el in root.iter(SSD + tag):
                src = el.get("source")
                if src is not None and src not in files:
                    sys.exit(f"package_ssp: {name}: {tag} source '{src}' is not among the "
                             "archive's entries")


def write_zip(output, files):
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True)
    parser.add_argument("--sources", required=True, help="folder with the .ssd and resources/")
    parser.add_argument("fmus", nargs="+", help="the .fmu files to include")
    args = parser.parse_args(argv)
    for fmu in args.fmus:
        if not os.path.isfile(fmu):
            parser.error(f"no FMU {fmu}")
    files = entries(args.sources, args.fmus)
    check_references(files)
    write_zip(args.output, files)
    return 0


if __name__ == "__main__":
    sys.exit(main())
