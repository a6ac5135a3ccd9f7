"""Atomic file writes: write a temporary file beside the target, then rename.

SPEC 6: saving keeps the mode of the file it replaces (a new file gets the
umask's default, as ``open()`` would give it), and a symbolic link is written
through to its target (the link stays a link).
"""
from __future__ import annotations

import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_target(path) -> Path:
    """The file a save of *path* really replaces: the final target of a
    symbolic link (a dangling link's target is created)."""
    p = Path(path)
    if p.is_symlink():
        return Path(os.path.realpath(p))
    return p


@contextmanager
def atomic_path(path):
    """Yield a temporary path in the target's folder; on success it replaces
    *path* (``os.replace``; through a symbolic link, its target), on error it
    is removed and *path* is untouched.  The new file gets the replaced file's
    permission bits, or the umask's default for a new file."""
    path = write_target(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    except OSError as e:
        raise type(e)(e.errno, f"cannot write {path}: {e.strerror}") from e
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix + ".tmp", dir=folder)
    except OSError as e:
        # name the destination the user chose, not the temporary file
        raise type(e)(e.errno, f"cannot write {path}: {e.strerror}") from e
    os.close(fd)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        try:
            os.replace(tmp, path)
        except OSError as e:
            raise type(e)(e.errno, f"cannot write {path}: {e.strerror}") from e
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_text(path, text: str) -> None:
    """Write *text* (UTF-8) to *path* atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
