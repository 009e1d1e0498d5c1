"""Zip archives (an SSP, an FMU) extracted safely: every entry checked before a single byte
is written (archive.py opens archives through this).
"""

from __future__ import annotations

import io
import os
import posixpath
import stat
import zipfile
import zlib
from pathlib import Path
from typing import Callable

from freefloat.errors import ArchiveError

# Limits far above any legitimate FreeFloat archive (the SSP is ~10 MB) and far below what a
# zip bomb expands to.
MAX_ENTRIES = 10_000
MAX_TOTAL_BYTES = 2 << 30
# Deflate compresses an FMU binary ~3:1 and XML ~10-20:1; 100:1 or more is what a bomb (a
# run of zeros, ~1000:1) claims. Entries below the floor may compress as they like. The whole
# content may not exceed what the archive's own size makes plausible either.
MAX_RATIO = 100
RATIO_FLOOR_BYTES = 1 << 20
_CHUNK = 1 << 20


def entry_name(archive: Path, name: str) -> str:
    """Returns the normalized relative path of an entry, or raises naming the entry."""
    def bad(why: str) -> ArchiveError:
        return ArchiveError(f"{archive.name}: entry '{name}' {why}; nothing was extracted")

    if not name or "\x00" in name:
        raise bad("has an empty or NUL-containing name")
    if "\\" in name:
        raise bad("contains a backslash (a Windows path separator)")
    if name.startswith("/") or (len(name) > 1 and name[1] == ":"):
        raise bad("is an absolute path")
    parts = [p for p in name.split("/") if p not in ("", ".")]
    if ".." in parts:
        raise bad("leaves the extraction directory ('..')")
    if not parts:
        raise bad("has no file name")
    return posixpath.join(*parts)


def _check_entry(archive: Path, info: zipfile.ZipInfo) -> str:
    rel = entry_name(archive, info.filename)
    mode = info.external_attr >> 16
    if stat.S_ISLNK(mode):
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' is a symbolic link; "
                           "nothing was extracted")
    # Type bits 0 (archivers that store permissions only) count as a regular file.
    if stat.S_IFMT(mode) not in (0, stat.S_IFREG, stat.S_IFDIR):
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' is not a regular file "
                           f"(mode {oct(mode)}); nothing was extracted")
    if info.flag_bits & 0x1:
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' is encrypted")
    return rel


def safe_extract(archive: str | os.PathLike, dest: str | os.PathLike,
                 only: Callable[[str], bool] | None = None,
                 member: bytes | None = None) -> list[Path]:
    """Extracts a zip archive into the directory dest after checking every entry.

    Rejected, before anything is written: absolute paths, '..' components, backslashes,
    symbolic links and other non-regular entries, duplicate names, encrypted entries, more
    than MAX_ENTRIES entries, an entry above RATIO_FLOOR_BYTES that claims more than
    MAX_RATIO times its compressed size, and more content in all than MAX_RATIO times the
    archive's size (plus RATIO_FLOOR_BYTES) or MAX_TOTAL_BYTES.

    Parameters:
        archive: path of the zip file (.ssp or .fmu).
        dest: an existing directory, normally a fresh temporary one.
        only: if given, only the entries whose normalized path it accepts are written (every
            entry is checked all the same).
        member: the content of a zip inside another one (an SSP's FMU, read from the SSP,
            not written), `archive` then its name in messages.

    Returns the extracted regular files.
    """
    archive, dest = Path(archive), Path(dest).resolve()
    try:
        zf = zipfile.ZipFile(archive if member is None else io.BytesIO(member))
    except (zipfile.BadZipFile, OSError) as e:
        raise ArchiveError(f"{archive.name}: not a readable zip archive ({e})") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > MAX_ENTRIES:
            raise ArchiveError(f"{archive.name}: {len(infos)} entries (limit {MAX_ENTRIES})")
        plan, seen, total = [], set(), 0
        size = archive.stat().st_size if member is None else len(member)
        limit = min(MAX_TOTAL_BYTES, MAX_RATIO * size + RATIO_FLOOR_BYTES)
        for info in infos:
            rel = _check_entry(archive, info)
            if rel in seen:
                raise ArchiveError(f"{archive.name}: entry '{info.filename}' appears twice; "
                                   "nothing was extracted")
            seen.add(rel)
            _check_ratio(archive, info)
            total += info.file_size
            if total > limit:
                raise ArchiveError(f"{archive.name}: its entries claim more than {limit} bytes "
                                   f"(at most {MAX_RATIO}x the archive's size, 2 GiB in all) at "
                                   f"'{info.filename}'; nothing was extracted")
            if only is None or only(rel):
                plan.append((info, rel))
        return [p for p in (_write_entry(zf, archive, dest, info, rel) for info, rel in plan)
                if p is not None]


def _check_ratio(archive: Path, info: zipfile.ZipInfo) -> None:
    """Refuses an entry whose claimed size is implausible for its compressed size."""
    if info.file_size <= RATIO_FLOOR_BYTES:
        return
    ratio = info.file_size / max(info.compress_size, 1)
    if ratio > MAX_RATIO:
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' claims {info.file_size} "
                           f"bytes from {info.compress_size} compressed (ratio {ratio:.0f}:1, "
                           f"limit {MAX_RATIO}:1); nothing was extracted")


def _write_entry(zf: zipfile.ZipFile, archive: Path, dest: Path, info: zipfile.ZipInfo,
                 rel: str) -> Path | None:
    target = dest / rel
    # The names were checked above; this guards against anything already inside dest.
    if not target.resolve().is_relative_to(dest):
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' resolves outside the "
                           "extraction directory")
    if info.is_dir():
        target.mkdir(parents=True, exist_ok=True)
        return None
    target.parent.mkdir(parents=True, exist_ok=True)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(target, flags, 0o755 if info.external_attr >> 16 & 0o111 else 0o644)
    written = 0
    try:
        with os.fdopen(fd, "wb") as out, zf.open(info) as src:
            while chunk := src.read(_CHUNK):
                written += len(chunk)
                if written > info.file_size:  # the header lied: stop a bomb early
                    raise ArchiveError(f"{archive.name}: entry '{info.filename}' is larger "
                                       "than its declared size")
                out.write(chunk)
    except (zipfile.BadZipFile, zlib.error, EOFError) as e:
        raise ArchiveError(f"{archive.name}: entry '{info.filename}' is corrupt ({e})") from None
    return target
