"""Bounded reading of user files: a size limit checked before reading, UTF-8 with a clear error.

Every parser of a user file (YAML, GeoJSON, CSV) reads through here, so a file that is a folder,
is missing, is larger than its kind may be, or is not UTF-8 gets one message naming it.
"""

from __future__ import annotations

import os
from pathlib import Path

from dfpipe.errors import InputError

MAX_CSV_BYTES = 64 * 1024 * 1024  # a viscometer or gauge series of 10^6 rows is about 40 MB


def check_file_size(path: str | os.PathLike, max_bytes: int, what: str = "file") -> Path:
    """The path of an existing file no larger than ``max_bytes``; else an InputError naming it."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"is a folder, not a {what}", file=str(p))
    if not p.is_file():
        raise InputError("file not found", file=str(p))
    size = p.stat().st_size
    if size > max_bytes:
        raise InputError(f"{size:,} bytes, more than the {max_bytes:,} a {what} may have", file=str(p))
    return p


def _decode(raw: bytes, file: str) -> str:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); save the file "
                         "as UTF-8", file=file) from None
    return text[1:] if text.startswith("\ufeff") else text


def read_bytes_bounded(path: str | os.PathLike, max_bytes: int, what: str = "file") -> bytes:
    """The file's bytes, refused with one message when missing, a folder, or over ``max_bytes``."""
    p = check_file_size(path, max_bytes, what)
    try:
        return p.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror or exc})", file=str(p)) from None


def read_text_bounded(path: str | os.PathLike, max_bytes: int, what: str = "file") -> str:
    """UTF-8 text of a bounded file (see :func:`read_bytes_bounded`)."""
    return _decode(read_bytes_bounded(path, max_bytes, what), str(path))
