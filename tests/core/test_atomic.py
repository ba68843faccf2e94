"""Crash-safe writes, sidecars, the checksum manifest, backups, walk-back and stop signals."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap

import pytest

from navzoo.core.atomic import (
    CheckpointError,
    ChecksumError,
    atomic_save,
    atomic_write,
    atomic_write_json,
    atomic_write_text,
    backup_path,
    first_loadable,
    remove_stale_temporaries,
    save_with_backup,
    sha256_file,
    sidecar_path,
    verify_checksum,
    write_manifest,
)
from navzoo.core.signals import StopRequest, stop_on_signals


def test_a_kill_in_the_middle_of_a_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "result.json"
    atomic_write_json(target, {"old": True})
    code = textwrap.dedent(f"""
        import os, signal
        from navzoo.core.atomic import atomic_write
        with atomic_write({str(target)!r}, "w") as f:
            f.write('{{"new": ')
            f.flush()
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    assert json.loads(target.read_text()) == {"old": True}
    assert [p.name for p in remove_stale_temporaries(tmp_path)] and not list(tmp_path.glob(".*.tmp"))


def test_an_error_inside_the_block_keeps_the_old_file_and_no_temporary(tmp_path):
    target = atomic_write_text(tmp_path / "a.txt", "old")
    with pytest.raises(RuntimeError, match="boom"), atomic_write(target, "w") as f:
        f.write("new")
        raise RuntimeError("boom")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_a_full_disk_names_the_file_and_cleans_up(tmp_path, monkeypatch):
    def no_space(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr("navzoo.core.atomic.os.fsync", no_space)
    with pytest.raises(OSError, match=r"could not write .*b\.bin: No space left") as err:
        atomic_save(tmp_path / "b.bin", lambda f: f.write(b"x" * 100))
    assert err.value.errno == errno.ENOSPC and not list(tmp_path.iterdir())


def test_mode_must_be_a_write_mode(tmp_path):
    with pytest.raises(ValueError, match="mode='a'"), atomic_write(tmp_path / "x", "a"):
        pass


def test_sidecar_is_sha256sum_format_and_catches_a_flipped_bit(tmp_path):
    path = atomic_save(tmp_path / "m.pt", lambda f: f.write(b"weights"), sidecar=True)
    digest, name = sidecar_path(path).read_text().split()
    assert name == "m.pt" and digest == sha256_file(path) and verify_checksum(path)
    path.write_bytes(b"weighst")
    with pytest.raises(ChecksumError, match=r"m\.pt does not match its checksum"):
        verify_checksum(path)
    assert issubclass(ChecksumError, CheckpointError) and issubclass(ChecksumError, ValueError)


def test_a_file_without_sidecar_is_unchecked_unless_required(tmp_path):
    path = tmp_path / "m.pt"
    path.write_bytes(b"x")
    assert verify_checksum(path) is False
    with pytest.raises(ChecksumError, match="has no checksum file m.pt.sha256"):
        verify_checksum(path, required=True)
    sidecar_path(path).write_text("not-a-digest  m.pt\n")
    with pytest.raises(ChecksumError, match="is not a sha256 checksum file"):
        verify_checksum(path)


def test_the_manifest_refuses_a_changed_file_even_without_its_sidecar(tmp_path):
    shipped = tmp_path / "checkpoints" / "nav" / "final_model.zip"
    shipped.parent.mkdir(parents=True)
    shipped.write_bytes(b"model")
    write_manifest(tmp_path / "checkpoints", [shipped])
    assert json.loads((tmp_path / "checkpoints" / "checkpoints.json").read_text())["sha256"] == {
        "nav/final_model.zip": sha256_file(shipped)}
    assert verify_checksum(shipped, required=True)
    shipped.write_bytes(b"modem")
    with pytest.raises(ChecksumError, match=r"checkpoints\.json"):
        verify_checksum(shipped)
    other = tmp_path / "checkpoints" / "nav" / "mine.zip"  # not listed: unchecked
    other.write_bytes(b"x")
    assert verify_checksum(other) is False


def test_save_with_backup_keeps_the_previous_version_with_its_sidecar(tmp_path):
    path = tmp_path / "checkpoint.pt"
    save_with_backup(path, lambda f: f.write(b"one"))
    save_with_backup(path, lambda f: f.write(b"two"))
    prev = backup_path(path)
    assert prev.name == "checkpoint.prev.pt" and prev.read_bytes() == b"one" and path.read_bytes() == b"two"
    assert verify_checksum(path) and verify_checksum(prev)


def test_first_loadable_walks_back_and_names_what_it_skipped(tmp_path):
    good, bad = tmp_path / "a", tmp_path / "b"
    good.write_text("1")
    bad.write_text("x")
    lines = []
    path, value = first_loadable([tmp_path / "missing", bad, good], lambda p: int(p.read_text()), log=lines.append)
    assert (path, value) == (good, 1)
    assert len(lines) == 1 and str(bad) in lines[0] and "invalid literal" in lines[0]
    assert first_loadable([tmp_path / "none"], int) == (None, None)
    with pytest.raises(CheckpointError, match="no checkpoint loads .tried b."):
        first_loadable([bad], lambda p: int(p.read_text()), log=lines.append)


def test_stop_request_records_the_first_signal_and_restores_the_handlers():
    before = signal.getsignal(signal.SIGTERM)
    with stop_on_signals() as request:
        assert signal.getsignal(signal.SIGTERM) is request and not request.requested
        os.kill(os.getpid(), signal.SIGTERM)
        assert request.requested and request.name == "SIGTERM" and request.exit_code == 143
        with pytest.raises(KeyboardInterrupt, match="second"):
            request(signal.SIGINT, None)
    assert signal.getsignal(signal.SIGTERM) is before
    assert StopRequest().exit_code == 0
