"""Crash-safe file writing shared by every package (checkpoints, models, summaries)."""

from __future__ import annotations

import glob
import os
import tempfile
from pathlib import Path


def nearest_existing(path: str | os.PathLike[str]) -> Path:
    """``path`` itself if it exists, else its nearest existing ancestor (the folder a new file
    or folder there would be made in)."""
    found = Path(path).resolve()
    while not found.exists() and found.parent != found:
        found = found.parent
    return found


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, mode: int = 0o644) -> Path:
    """Write ``data`` to ``path`` so that a crash leaves either the old file or the new one.

    Writes a temporary file in the same folder, fsyncs it, renames it over ``path`` and fsyncs
    the folder.  ``mode`` is the new file's permission bits.  The temporary file's name holds the
    writer's pid; temporary files that writers killed mid-write left behind (SIGKILL cannot be
    cleaned up after) are removed by the next successful write.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f"{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    dir_fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)
    _remove_orphans(path)
    return path


def _remove_orphans(path: Path) -> None:
    """Delete ``<name>.<pid>.*.tmp`` files next to ``path`` whose writer process is gone."""
    for leftover in path.parent.glob(f"{glob.escape(path.name)}.*.tmp"):
        pid_text = leftover.name[len(path.name) + 1 :].split(".", 1)[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        leftover.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True
