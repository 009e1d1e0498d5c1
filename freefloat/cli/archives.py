"""The archive a command runs: an SSP file, or the --out folder of `freefloat fmus`."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

from freefloat.errors import SspError

_VERSION = re.compile(rb'fmiVersion\s*=\s*"([^"]*)"')


def archive_of(text: str) -> str:
    """The file given, or in a folder its freefloat.ssp; a folder without one is refused
    saying what it holds (FMI 3.0 FMUs: `freefloat fmus --fmi 3` writes no SSP 1.0 archive)."""
    folder = Path(text)
    if not folder.is_dir():
        return text
    if (folder / "freefloat.ssp").is_file():
        return str(folder / "freefloat.ssp")
    fmus = sorted(folder.glob("*.fmu"))
    if fmus and all(fmi_version(f) == "3.0" for f in fmus):
        raise SspError(f"{text}: FMI 3.0 FMUs and no freefloat.ssp (`freefloat fmus --fmi 3` "
                       "writes none: SSP 1.0 wires FMI 2.0 FMUs); write the set again without "
                       "--fmi 3, into another folder, and run that")
    raise SspError(f"{text}: a folder without freefloat.ssp (give an SSP archive, or the --out "
                   "folder of `freefloat fmus`)")


def fmi_version(fmu: Path) -> str:
    """The fmiVersion attribute of an FMU's modelDescription.xml, read as text from its
    first bytes (nothing is parsed); "" when the FMU cannot be read."""
    try:
        with zipfile.ZipFile(fmu) as z, z.open("modelDescription.xml") as f:
            m = _VERSION.search(f.read(4096))
    except (OSError, KeyError, zipfile.BadZipFile):
        return ""
    return m.group(1).decode("ascii", "replace") if m else ""
