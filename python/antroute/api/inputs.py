"""The one guard every file antroute reads goes through: a regular file (not a device such as
/dev/zero, a pipe or a folder) of at most a size for its kind, checked before a byte is read.

Scenario files are read by the core, which applies the same rule (`MAX_SCENARIO_BYTES`); every
other file (DEMs, obstacle rasters, MovingAI maps and problem files, GIS layers, result files)
is checked here, by :func:`check` before a library opens the path, or read whole by
:func:`read_text`, which checks the opened file itself and stops reading one byte past the
limit (a file that grows while it is read is refused too).

What a container's members hold (an `.npz` array, a compressed GeoTIFF, a PNG) is checked
by its loader from the member's header, before anything is decompressed.
"""

from __future__ import annotations

import os
import stat

from antroute.errors import ScenarioError

#: Text files (MovingAI maps and problems, result JSON files): the core's scenario file limit.
MAX_TEXT_BYTES = 64 << 20
#: Binary data files (DEMs, obstacle rasters, GIS layers).
MAX_DATA_BYTES = 2 << 30


class FileRefused(ScenarioError):
    """A file refused before reading: not a regular file, or larger than its kind allows.
    `path` is the file, `reason` what is wrong and `allowed` what is allowed."""

    def __init__(self, path: str, reason: str, what: str, limit: int):
        self.path, self.reason = path, reason
        self.allowed = f"{what} is a regular file of at most {_size(limit)}"
        super().__init__(f"{path}: {reason}; {self.allowed}")


def _size(n: int) -> str:
    if n >= 1 << 30 and n % (1 << 30) == 0:
        return f"{n >> 30} GiB"
    if n >= 1 << 20 and n % (1 << 20) == 0:
        return f"{n >> 20} MiB"
    return f"{n:,} bytes"


def _judge(info: os.stat_result, path: str, what: str, limit: int) -> int:
    if not stat.S_ISREG(info.st_mode):
        raise FileRefused(path, "not a regular file (a device, pipe or folder)", what, limit)
    if info.st_size > limit:
        raise FileRefused(path, f"{info.st_size:,} bytes", what, limit)
    return info.st_size


def check(path: str | os.PathLike[str], what: str, limit: int = MAX_DATA_BYTES) -> int:
    """The size of `path` after checking that it is a regular file of at most `limit` bytes;
    `what` names the kind of file in the refusal ("a DEM"). A file that cannot be looked at
    raises the `OSError` of `os.stat` (its caller words it); one refused raises
    :class:`FileRefused`. Does not open the file (a pipe would block)."""
    path = os.fspath(path)
    return _judge(os.stat(path), path, what, limit)


def read_bytes(path: str | os.PathLike[str], what: str, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of `path`, checked as :func:`check` does on the opened file itself (opened
    without blocking, so a pipe is refused rather than waited on), reading at most one byte past
    `limit`."""
    path = os.fspath(path)
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        _judge(os.fstat(fd), path, what, limit)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    with open(fd, "rb", closefd=True) as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise FileRefused(path, f"grew past {_size(limit)} while being read", what, limit)
    return data


def read_text(
    path: str | os.PathLike[str], what: str, limit: int = MAX_TEXT_BYTES, encoding: str = "utf-8"
) -> str:
    """The text of `path`, read as :func:`read_bytes` reads it; a `UnicodeDecodeError` when it is
    not `encoding`."""
    return read_bytes(path, what, limit).decode(encoding)


def zip_directory(path: str | os.PathLike[str]) -> tuple[int, int] | None:
    """(members, bytes) of a zip archive's central directory as its end record declares them
    (ZIP64 too), read from the file's last 64 KiB alone: `zipfile` reads that many bytes and
    holds a few hundred bytes of memory per member, so a container's loader checks them first.
    None when there is no end record (not a zip archive)."""
    import struct

    with open(path, "rb") as f:
        size = f.seek(0, os.SEEK_END)
        f.seek(max(0, size - (22 + 0xFFFF)))
        tail = f.read()
        at = tail.rfind(b"PK\x05\x06")
        if at < 0 or len(tail) - at < 22:
            return None
        entries, directory = struct.unpack_from("<HL", tail, at + 10)
        zip64 = at >= 20 and tail[at - 20 : at - 16] == b"PK\x06\x07"
        if not zip64 or (entries != 0xFFFF and directory != 0xFFFFFFFF):
            return entries, directory
        # ZIP64: the locator before the end record gives the ZIP64 end record's offset
        (offset,) = struct.unpack_from("<Q", tail, at - 12)
        f.seek(offset)
        record = f.read(56)
        if len(record) < 56 or record[:4] != b"PK\x06\x06":
            return None
        return struct.unpack_from("<QQ", record, 32)


__all__ = [
    "MAX_DATA_BYTES",
    "MAX_TEXT_BYTES",
    "FileRefused",
    "check",
    "read_bytes",
    "read_text",
    "zip_directory",
]
