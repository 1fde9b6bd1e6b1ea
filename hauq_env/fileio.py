"""Files that are complete or absent: atomic writes, staged folders and writer locks.

Every artefact the project writes (models, statistics, configurations, summaries, CSV,
figures) goes through these helpers. A file is written to a temporary name in its own
folder, flushed to disk and renamed into place (``os.replace``, atomic on POSIX), so a
kill at any moment leaves either the old file or the new one. A folder of results is
built under a temporary name and renamed into place as a whole (:func:`staged_folder`).
A lock file refuses a second writer of the same folder (:class:`FolderLock`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "LOCK_NAME",
    "unwritable_reason",
    "lock_holder",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_json",
    "atomic_save",
    "staged_folder",
    "sha256_file",
    "FolderLock",
    "LockedError",
    "TEMP_MARK",
    "remove_partials",
]

#: Marks a temporary file or folder; such a name is never a complete artefact.
TEMP_MARK = ".partial-"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# Temporary names are created private (0600 / 0700); what is renamed into place gets the
# permissions an ordinary open() or mkdir() would have given it.
_FILE_MODE = 0o666 & ~_umask()
_DIR_MODE = 0o777 & ~_umask()


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _temp_path(path: Path) -> Path:
    fd, name = tempfile.mkstemp(prefix=f".{path.name}{TEMP_MARK}", dir=path.parent)
    os.close(fd)
    os.chmod(name, _FILE_MODE)
    return Path(name)


def atomic_save(path: Path | str, write: Callable[[Path], Any]) -> Path:
    """Call ``write(tmp)`` to write a temporary file beside ``path``, then rename it to
    ``path``. The temporary name keeps ``path``'s suffix (some writers add one).

    Raises:
        whatever ``write`` raises (the temporary file is removed).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temp_path(path)
    tmp_named = tmp.with_name(tmp.name + path.suffix)  # e.g. savefig picks the format
    try:
        tmp.replace(tmp_named)
        write(tmp_named)
        with open(tmp_named, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_named, path)
    except BaseException:
        for p in (tmp, tmp_named):
            with contextlib.suppress(OSError):
                p.unlink()
        raise
    _fsync_dir(path.parent)
    return path


def atomic_write_bytes(path: Path | str, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    return atomic_save(path, lambda tmp: tmp.write_bytes(data))


def atomic_write_text(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: Path | str, obj: Any, **kwargs: Any) -> Path:
    """Write ``obj`` as JSON (indent 2 by default) to ``path`` atomically."""
    kwargs.setdefault("indent", 2)
    return atomic_write_text(path, json.dumps(obj, **kwargs) + "\n")


@contextlib.contextmanager
def staged_folder(final: Path | str, *, replace: bool = False) -> Iterator[Path]:
    """Build a folder under a temporary name beside ``final`` and rename it into place
    when the block ends without an exception (removed otherwise).

    Args:
        final: the folder to create.
        replace: an existing ``final`` is replaced (it is moved aside first and removed
            after the new folder is in place); otherwise it must not exist.

    Raises:
        FileExistsError: ``final`` exists and ``replace`` is false.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    if final.exists() and not replace:
        raise FileExistsError(f"{final} exists")
    stage = Path(tempfile.mkdtemp(prefix=f".{final.name}{TEMP_MARK}", dir=final.parent))
    os.chmod(stage, _DIR_MODE)
    try:
        yield stage
        old = None
        if final.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{final.name}.old{TEMP_MARK}",
                                        dir=final.parent))
            os.rmdir(old)
            os.replace(final, old)
        os.replace(stage, final)
        _fsync_dir(final.parent)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise


def remove_partials(final: Path | str) -> list[Path]:
    """Remove what interrupted writes of ``final`` left beside it (temporary files and
    staged folders of that name). Call it only while holding the writer's lock.

    Returns:
        The removed paths.
    """
    final = Path(final)
    removed = []
    for p in final.parent.glob(f".{final.name}*{TEMP_MARK}*"):
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                p.unlink()
        removed.append(p)
    return removed


def sha256_file(path: Path | str, chunk: int = 1 << 20) -> str:
    """Hex SHA-256 of a file's content."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk):
            h.update(block)
    return h.hexdigest()


class LockedError(RuntimeError):
    """Another live process holds the folder's lock."""


#: A folder's lock file (:class:`FolderLock`), unless a caller names another.
LOCK_NAME = ".lock"


class FolderLock:
    """An exclusive writer lock on a folder: an OS lock (``flock``) on the file
    ``<folder>/.lock``, which also holds the owner's process id for the messages. The OS
    releases the lock when its process ends, however it ends, so a lock file left by a
    killed writer blocks nothing, whatever process reuses its id. Use as a context
    manager.

    Raises:
        LockedError: another process holds the lock (the message names it).
    """

    #: Tries, 20 ms apart, before a held lock is reported (a reader's probe holds it for
    #: microseconds).
    TRIES = 5

    def __init__(self, folder: Path | str, name: str = LOCK_NAME) -> None:
        self.path = Path(folder) / name
        self._fd: int | None = None

    def acquire(self) -> FolderLock:
        """Take the lock.

        Raises:
            LockedError: another process holds it.
            OSError: the folder or the lock file cannot be created.
        """
        import fcntl
        import time

        self.path.parent.mkdir(parents=True, exist_ok=True)
        for attempt in range(self.TRIES):
            fd = os.open(self.path, os.O_CREAT | os.O_RDWR, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = _read_owner(fd)
                os.close(fd)
                if attempt == self.TRIES - 1:
                    raise LockedError(f"{self.path.parent} is being written by process "
                                      f"{owner or '?'} (lock file {self.path})") from None
                time.sleep(0.02)
                continue
            if _same_file(fd, self.path):
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                self._fd = fd
                return self
            os.close(fd)  # locked a file its owner had just removed: take the new one
        raise LockedError(f"could not take the lock {self.path}")

    def release(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                self.path.unlink()  # while still held: a waiter then locks a fresh file
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def lock_holder(path: Path | str) -> int | None:
    """The process id of the holder of the :class:`FolderLock` file ``path`` (``None``:
    not held, whatever the file says). Probes with a shared lock for an instant."""
    import fcntl

    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return _read_owner(fd) or -1
    else:
        return None
    finally:
        os.close(fd)


def _read_owner(fd: int) -> int | None:
    try:
        return int(os.pread(fd, 32, 0).decode().strip())
    except (OSError, ValueError):
        return None


def _same_file(fd: int, path: Path) -> bool:
    try:
        return os.fstat(fd).st_ino == os.stat(path).st_ino
    except OSError:
        return False


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def unwritable_reason(folder: Path | str) -> str | None:
    """Why a folder cannot be created or written at ``folder`` (``None``: it can), found
    without creating it: the path or its nearest existing ancestor is a file, or a probe
    file cannot be created in that ancestor (read-only, a virtual file system, no
    permission)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        return f"{folder} is a file, not a folder"
    ancestor = folder if folder.exists() else folder.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        return f"{ancestor} is a file, not a folder"
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-probe-", dir=ancestor)
    except OSError as exc:
        return f"{ancestor} cannot be written ({exc.strerror or exc})"
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)
    return None
