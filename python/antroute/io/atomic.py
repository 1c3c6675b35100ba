"""Writing a file whole or not at all: every file a command writes (`--json`, `--plot`,
`--export`, `export --out`, `generate --out`, `reproduce`'s report and figures, animations) is
written to a temporary file in the same folder, flushed to disk, and then renamed over the old
one (`os.replace`, atomic on POSIX). On any error, a full disk or a file-size limit among them,
the old file is left as it was and the temporary one is removed; the error names the file asked
for, never the temporary one.

A target that exists and is not a regular file (`/dev/stdout`, `/dev/null`, a pipe) cannot be
replaced: it is written in place. A symbolic link is followed: the file it points to is replaced.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from collections.abc import Iterator


def _fsync_folder(folder: str) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return  # a folder that cannot be opened for reading: the rename is still atomic
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _create(folder: str, name: str, ext: str) -> str:
    """A new empty file `.NAME.RANDOM.tmpEXT` in `folder`, created as `open` creates one (mode
    0666 less the umask), so that the replaced file has the permissions a plain write gives."""
    for _ in range(100):
        tmp = os.path.join(folder, f".{name}.{secrets.token_hex(4)}.tmp{ext}")
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {name} in {folder}")


@contextlib.contextmanager
def replacing(path: str | os.PathLike[str], *, durable: bool = True) -> Iterator[str]:
    """A temporary path to write in place of `path` (in the same folder, with the same
    extension, so that writers choosing a format by extension choose the same one). When the
    block ends normally it replaces `path`; when it raises, `path` is untouched, the temporary
    file removed, and an `OSError` re-raised naming `path`. `durable` fsyncs the file before the
    rename and the folder after it (what a database does), so that a crash leaves the old file
    or the new one, never an empty one."""
    path = os.fspath(path)
    target = os.path.realpath(path) if os.path.islink(path) else path
    try:
        old = os.stat(target)
    except FileNotFoundError:
        old = None
    except OSError as e:
        raise OSError(e.errno, e.strerror, path) from e
    if old is not None and not stat.S_ISREG(old.st_mode):
        yield path  # a device or a pipe: nothing to replace
        return
    folder = os.path.dirname(target) or "."
    name = os.path.basename(target)
    try:
        tmp = _create(folder, name, os.path.splitext(name)[1])
    except OSError as e:
        raise OSError(e.errno, e.strerror, path) from e
    try:
        yield tmp
        if old is not None:
            os.chmod(tmp, stat.S_IMODE(old.st_mode))
        if durable:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.replace(tmp, target)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise OSError(e.errno, e.strerror or str(e), path) from e
        raise
    if durable:
        _fsync_folder(folder)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """`data` as the whole of `path`, or nothing changed (:func:`replacing`)."""
    with replacing(path) as tmp, open(tmp, "wb") as f:
        f.write(data)


def write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> None:
    """`text` as the whole of `path`, or nothing changed (:func:`replacing`)."""
    with replacing(path) as tmp, open(tmp, "w", encoding=encoding) as f:
        f.write(text)


def save_figure(fig, path: str | os.PathLike[str], **options) -> None:
    """A matplotlib figure saved to `path` whole or not at all, in the format its extension
    names (matplotlib's default one without an extension); a file object (`io.BytesIO`) is
    written as matplotlib writes it."""
    if not isinstance(path, str | os.PathLike):
        fig.savefig(path, **options)
        return
    ext = os.path.splitext(os.fspath(path))[1][1:].lower()
    if not ext:
        import matplotlib

        ext = matplotlib.rcParams["savefig.format"]
    with replacing(path) as tmp:
        fig.savefig(tmp, format=ext, **options)


__all__ = ["replacing", "save_figure", "write_bytes", "write_text"]
