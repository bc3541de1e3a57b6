"""Writing files whole, and the user's cache folder, checked.

Every file the project writes goes through :func:`atomic_file` (or :func:`write_atomic`): the
bytes go to a new temporary file beside the target (``tempfile.mkstemp``: a fresh name opened
with ``O_CREAT | O_EXCL``, so a file or symlink planted at any name is never written through),
are flushed to disk, and the temporary file is renamed over the target.  A process killed
part way leaves the previous file whole (or none) and at most a stray ``.NAME.*.tmp``; a
reader never sees half a file.

:func:`cache_dir` is the folder under ``$XDG_CACHE_HOME/rlcore`` (default ``~/.cache``) where
long runs keep checkpoints and results.  It is created private (``0o700``), and a folder on the
way that is a symlink, is owned by another user, or is writable by its group or others is
refused with :class:`InputError`: a file planted there would otherwise be read by this user's
process.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from .errors import InputError

#: Permissions of a written file before the umask (what ``open(path, "w")`` would give).
FILE_MODE = 0o666


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _umask()


@contextlib.contextmanager
def atomic_file(path, mode: str = "wb", *, private: bool = False):
    """A file object to write ``path`` through; on a clean exit it replaces ``path`` whole.

    ``mode`` is ``"wb"`` or ``"w"`` (UTF-8 text).  On an exception the temporary file is removed
    and ``path`` is left as it was.  ``private`` keeps the file readable by its owner only
    (checkpoints, cache entries); otherwise it gets the permissions a plain write would give."""
    if mode not in ("wb", "w"):
        raise ValueError(f"atomic_file writes in mode 'wb' or 'w', not {mode!r}")
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o600 if private else FILE_MODE & ~_UMASK)
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _sync_dir(path.parent)


def _sync_dir(folder: Path) -> None:
    """Make the rename itself durable (where the system allows opening a folder)."""
    try:
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(path, data: bytes | str, *, private: bool = False) -> Path:
    """Write ``data`` (bytes, or text as UTF-8) to ``path`` whole (:func:`atomic_file`)."""
    with atomic_file(path, "wb", private=private) as f:
        f.write(data.encode("utf-8") if isinstance(data, str) else data)
    return Path(path)


def cache_root() -> Path:
    """``$XDG_CACHE_HOME/rlcore``, or ``~/.cache/rlcore`` (not created)."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "rlcore"


def _check_private(folder: Path) -> None:
    """:class:`InputError` unless ``folder`` is a real folder of this user that only they can write."""
    try:
        info = os.lstat(folder)
    except OSError as err:
        raise InputError(f"Cannot use the cache folder {folder}: {err.strerror}.") from None
    if stat.S_ISLNK(info.st_mode) or not stat.S_ISDIR(info.st_mode):
        raise InputError(f"The cache folder {folder} is not a folder (a symlink or a file); remove it.")
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        raise InputError(f"The cache folder {folder} belongs to another user; remove it or set XDG_CACHE_HOME.")
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        raise InputError(f"The cache folder {folder} can be written by other users; "
                         f"run chmod go-w {folder} or remove it.")


def cache_dir(*parts: str, create: bool = True) -> Path:
    """``cache_root() / parts...``, every folder from ``rlcore`` down checked by :func:`_check_private`
    (and created ``0o700`` where missing, unless ``create`` is false: then a missing folder is
    returned unchecked, for a reader to find nothing there)."""
    folder = cache_root()
    for part in ("", *parts):
        if part:
            if part in (".", "..") or "/" in part or os.sep in part:
                raise ValueError(f"not a folder name: {part!r}")
            folder = folder / part
        if not folder.exists() and not folder.is_symlink():
            if not create:
                return cache_root().joinpath(*parts)
            try:
                folder.mkdir(mode=0o700, parents=True, exist_ok=True)
            except OSError as err:
                raise InputError(f"Cannot create the cache folder {folder}: {err.strerror}.") from None
        _check_private(folder)
    return folder
