"""Crash-safe file writes and sha256 sidecars for everything a run or a result persists.

A write goes to a temporary file in the destination's folder, is flushed and fsynced, and
then takes the destination's name with ``os.replace`` (atomic on POSIX within one file
system); the folder is fsynced too, so the rename survives a power cut. A process killed at
any point leaves either the old file or the new one, never a truncated one; an ``OSError``
(a full disk, a quota) removes the temporary file and re-raises naming the destination.

``save_with_backup`` keeps the previous version of a fixed-name checkpoint as
``<stem>.prev<suffix>``, and ``first_loadable`` walks a newest-first list of checkpoints to
the newest one that loads, reporting each one it skipped and why: a run keeps what it had
checkpointed even when its newest file was damaged after it was written.

A *sidecar* ``<file>.sha256`` holds the file's sha256 in ``sha256sum`` format
(``<hex>  <name>``), so ``sha256sum -c`` checks it too. ``verify_checksum`` refuses a file
whose digest differs (a bit flip, a tampered download) with ``ChecksumError`` naming it;
a file without a sidecar is not checked. A *manifest* ``checkpoints.json`` lists the
sha256 of the checkpoints shipped in and below its folder (``write_manifest``);
``verify_checksum`` checks a file against it too, so a shipped checkpoint whose sidecar was
deleted along with the tampering is still refused. Written by hand because neither the standard
library nor numpy offers an atomic replace with fsync of file and folder.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO

__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "atomic_write_json", "atomic_save",
           "save_with_backup", "backup_path", "first_loadable", "sha256_file", "sidecar_path", "write_sidecar",
           "verify_checksum", "find_manifest", "write_manifest", "remove_stale_temporaries",
           "MANIFEST_NAME", "CheckpointError", "ChecksumError"]

SIDECAR_SUFFIX = ".sha256"
MANIFEST_NAME = "checkpoints.json"


class CheckpointError(RuntimeError):
    """A checkpoint file is missing, unreadable, damaged or does not fit the env."""


class ChecksumError(CheckpointError, ValueError):
    """A file's sha256 differs from the one its sidecar records (a ValueError too: a bad file is a bad input)."""


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # some file systems do not open folders; the rename itself is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: str = "wb") -> Iterator[IO]:
    """Context manager: a file object whose content replaces ``path`` only when the block ends cleanly."""
    if mode not in ("wb", "w"):
        raise ValueError(f"mode={mode!r}: atomic writes are 'wb' or 'w'")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8"})) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and not isinstance(exc, FileNotFoundError | PermissionError):
            raise OSError(exc.errno, f"could not write {path}: {exc.strerror or exc}") from exc
        raise
    _fsync_dir(path.parent)


def remove_stale_temporaries(folder: str | Path) -> list[Path]:
    """Delete the temporary files ``atomic_write`` left in ``folder`` when a process died mid-write.

    Only for a folder no other process is writing to (a run's own folder at its start).
    """
    stale = [p for p in Path(folder).glob(".*.tmp") if p.is_file()]
    for p in stale:
        p.unlink(missing_ok=True)
    return stale


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_write(path, "wb") as f:
        f.write(data)
    return Path(path)


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_write(path, "w") as f:
        f.write(text)
    return Path(path)


def atomic_write_json(path: str | Path, obj, indent: int | None = 2, end: str = "\n", **dumps_kwargs) -> Path:
    """``json.dumps(obj)`` + ``end`` written to ``path`` atomically; returns the path."""
    return atomic_write_text(path, json.dumps(obj, indent=indent, **dumps_kwargs) + end)


def atomic_save(path: str | Path, writer: Callable[[IO], object], sidecar: bool = False) -> Path:
    """``writer(file_object)`` into ``path`` atomically (``torch.save(obj, f)``, ``model.save(f)``, ...).

    ``sidecar=True`` also writes ``<path>.sha256``: the old sidecar is removed first, so a
    kill between the two writes leaves a file without a sidecar (unchecked), never a file
    with a stale one.
    """
    path = Path(path)
    if sidecar:
        sidecar_path(path).unlink(missing_ok=True)
    with atomic_write(path, "wb") as f:
        writer(f)
    if sidecar:
        write_sidecar(path)
    return path


def backup_path(path: str | Path) -> Path:
    """``<stem>.prev<suffix>``: where ``save_with_backup`` keeps the previous version of ``path``."""
    path = Path(path)
    return path.with_name(f"{path.stem}.prev{path.suffix}")


def save_with_backup(path: str | Path, writer: Callable[[IO], object]) -> Path:
    """``atomic_save(path, writer, sidecar=True)``, first moving the current file (and sidecar) to ``backup_path``.

    The moves are ordered so that a kill between any two steps leaves at least one complete
    checkpoint whose sidecar, if it has one, matches it.
    """
    path, prev = Path(path), backup_path(path)
    if path.exists():
        sidecar_path(prev).unlink(missing_ok=True)
        os.replace(path, prev)
        if sidecar_path(path).exists():
            os.replace(sidecar_path(path), sidecar_path(prev))
    return atomic_save(path, writer, sidecar=True)


def first_loadable(candidates, load: Callable[[Path], object], log: Callable[[str], object] = print):
    """(path, load(path)) for the first of ``candidates`` (newest first) that loads; (None, None) if none exist.

    Missing paths are passed over silently; a path whose ``load`` raises is skipped with a
    ``log`` line naming it and the reason. When files exist and none loads, raises the last
    error, its message listing every file tried.
    """
    tried, last = [], None
    for path in candidates:
        path = Path(path)
        if not path.exists():
            continue
        try:
            return path, load(path)
        except (KeyboardInterrupt, SystemExit):
            raise
        except Exception as exc:  # noqa: BLE001 (any failure to load means: try the one before it)
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            log(f"skipping checkpoint {path}: {reason}")
            tried.append(path.name)
            last = exc
    if last is not None:
        raise CheckpointError(f"no checkpoint loads (tried {', '.join(tried)}); last error: {last}") from last
    return None, None


def sha256_file(path: str | Path, chunk: int = 1 << 20) -> str:
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def sidecar_path(path: str | Path) -> Path:
    """``<path>.sha256``."""
    path = Path(path)
    return path.with_name(path.name + SIDECAR_SUFFIX)


def write_sidecar(path: str | Path) -> Path:
    """Write ``<path>.sha256`` (``sha256sum`` format) for the file at ``path``; returns the sidecar's path."""
    path = Path(path)
    return atomic_write_text(sidecar_path(path), f"{sha256_file(path)}  {path.name}\n")


def find_manifest(path: str | Path) -> tuple[Path, str] | None:
    """(manifest, key) of the nearest ``checkpoints.json`` in a folder above ``path`` that lists it, or None."""
    path = Path(path).resolve()
    for folder in path.parents:
        manifest = folder / MANIFEST_NAME
        if manifest.is_file():
            key = path.relative_to(folder).as_posix()
            try:
                entries = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise ChecksumError(f"checksum manifest {manifest} does not parse ({exc}); refusing to load {path}") \
                    from None
            if key in entries.get("sha256", {}):
                return manifest, key
    return None


def write_manifest(folder: str | Path, paths) -> Path:
    """Write ``<folder>/checkpoints.json``: the sha256 of each of ``paths`` (relative to ``folder``), sorted."""
    folder = Path(folder)
    entries = {Path(p).resolve().relative_to(folder.resolve()).as_posix(): sha256_file(p) for p in paths}
    return atomic_write_json(folder / MANIFEST_NAME, {"sha256": dict(sorted(entries.items()))})


def verify_checksum(path: str | Path, required: bool = False) -> bool:
    """Check ``path`` against its sidecar and the manifest listing it; True when something checked it.

    Raises ``ChecksumError`` naming the file on a mismatch with either, on an unreadable
    sidecar or manifest, or (``required=True``) when neither lists the file. A file that
    neither lists is loaded unchecked (a user's own checkpoint copied without its sidecar).
    """
    path = Path(path)
    checked = False
    listed = find_manifest(path)
    if listed is not None:
        manifest, key = listed
        expected = json.loads(manifest.read_text(encoding="utf-8"))["sha256"][key]
        actual = sha256_file(path)
        if actual != expected:
            raise ChecksumError(f"{path} does not match its entry in {manifest} (sha256 {expected[:12]}..., "
                                f"file: {actual[:12]}...): it is corrupt or was modified; refusing to load it")
        checked = True
    side = sidecar_path(path)
    if not side.is_file():
        if required and not checked:
            raise ChecksumError(f"{path} has no checksum file {side.name}; refusing to load it")
        return checked
    fields = side.read_text(encoding="utf-8", errors="replace").split()
    expected = fields[0].lower() if fields else ""
    if len(expected) != 64 or any(c not in "0123456789abcdef" for c in expected):
        raise ChecksumError(f"{side} is not a sha256 checksum file; refusing to load {path}")
    actual = sha256_file(path)
    if actual != expected:
        raise ChecksumError(f"{path} does not match its checksum ({side.name}: sha256 {expected[:12]}..., "
                            f"file: {actual[:12]}...): it is corrupt or was modified; refusing to load it")
    return True
