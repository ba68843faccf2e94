"""navzoo.core.atomic and signals: the documented defaults, formats and messages, and the edge cases
test_atomic.py does not reach (empty exception messages, empty or foreign sidecars, manifests that
list nothing or do not parse, non-ASCII names under an ASCII locale, a stale temporary that another
cleaner removes first, a first signal that must not raise).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import navzoo
from navzoo.core.atomic import (
    CheckpointError,
    ChecksumError,
    atomic_save,
    atomic_write_bytes,
    atomic_write_json,
    first_loadable,
    remove_stale_temporaries,
    sha256_file,
    sidecar_path,
    verify_checksum,
    write_manifest,
)
from navzoo.core.signals import StopRequest

HEX12 = "[0-9a-f]{12}"


def test_atomic_write_bytes_writes_the_bytes_and_returns_the_path(tmp_path):
    target = tmp_path / "sub" / "blob.bin"
    out = atomic_write_bytes(str(target), b"\x00\x01payload")
    assert out == target and isinstance(out, Path)
    assert target.read_bytes() == b"\x00\x01payload"
    assert sorted(p.name for p in target.parent.iterdir()) == ["blob.bin"]


def test_atomic_write_json_is_indented_by_two_and_passes_dumps_options(tmp_path):
    path = atomic_write_json(tmp_path / "r.json", {"b": 1, "a": [1, 2]})
    assert path.read_text() == json.dumps({"b": 1, "a": [1, 2]}, indent=2) + "\n"
    assert path.read_text().splitlines()[1] == '  "b": 1,'
    atomic_write_json(path, {"b": 1, "a": 2}, indent=None, end="", sort_keys=True)
    assert path.read_text() == '{"a": 2, "b": 1}'


def test_atomic_save_writes_no_sidecar_unless_asked(tmp_path):
    path = atomic_save(tmp_path / "m.pt", lambda f: f.write(b"w"))
    assert path.read_bytes() == b"w" and not sidecar_path(path).exists()
    assert verify_checksum(path) is False


class Silent(Exception):
    pass


def test_first_loadable_names_an_exception_without_message_by_its_type(tmp_path):
    a, b = tmp_path / "a.pt", tmp_path / "b.pt"
    a.write_text("1")
    b.write_text("2")

    def load(path):
        raise Silent()

    lines = []
    with pytest.raises(CheckpointError) as err:
        first_loadable([b, a], load, log=lines.append)
    assert lines == [f"skipping checkpoint {b}: Silent", f"skipping checkpoint {a}: Silent"]
    assert str(err.value).startswith("no checkpoint loads (tried b.pt, a.pt); last error: ")
    assert isinstance(err.value.__cause__, Silent)


def test_a_mismatch_message_shows_twelve_hex_digits_of_each_digest(tmp_path):
    path = atomic_save(tmp_path / "m.pt", lambda f: f.write(b"weights"), sidecar=True)
    expected = sha256_file(path)
    path.write_bytes(b"tampered")
    actual = sha256_file(path)
    message = (rf"^{path} does not match its checksum \(m\.pt\.sha256: sha256 {expected[:12]}\.\.\., "
               rf"file: {actual[:12]}\.\.\.\): it is corrupt or was modified; refusing to load it$")
    with pytest.raises(ChecksumError, match=message):
        verify_checksum(path)
    shipped = tmp_path / "ship" / "final.zip"
    shipped.parent.mkdir()
    shipped.write_bytes(b"model")
    write_manifest(tmp_path / "ship", [shipped])
    old = sha256_file(shipped)
    shipped.write_bytes(b"modem")
    with pytest.raises(ChecksumError, match=rf"^{shipped} does not match its entry in {tmp_path / 'ship'}/checkpoints"
                                            rf"\.json \(sha256 {old[:12]}\.\.\., file: {HEX12}\.\.\.\): it is corrupt"):
        verify_checksum(shipped)


@pytest.mark.parametrize("content", ["", "\n", "abc123  m.pt\n", "g" * 64 + "  m.pt\n", "0" * 63 + "  m.pt\n"])
def test_an_empty_or_malformed_sidecar_is_not_a_checksum_file(tmp_path, content):
    path = tmp_path / "m.pt"
    path.write_bytes(b"x")
    sidecar_path(path).write_text(content)
    with pytest.raises(ChecksumError, match=rf"^{sidecar_path(path)} is not a sha256 checksum file; refusing to load"):
        verify_checksum(path)


def test_an_uppercase_digest_and_a_sidecar_in_another_encoding_still_check(tmp_path):
    path = tmp_path / "modèle.pt"
    path.write_bytes(b"weights")
    # written by a tool in latin-1: the name is not valid UTF-8, the digest is what counts
    sidecar_path(path).write_bytes(sha256_file(path).upper().encode() + "  modèle.pt\n".encode("latin-1"))
    assert verify_checksum(path) is True
    path.write_bytes(b"other")
    with pytest.raises(ChecksumError, match="does not match its checksum"):
        verify_checksum(path)


def test_a_manifest_that_lists_nothing_leaves_files_unchecked(tmp_path):
    (tmp_path / "checkpoints.json").write_text("{}")
    path = tmp_path / "m.pt"
    path.write_bytes(b"x")
    assert verify_checksum(path) is False
    with pytest.raises(ChecksumError, match="has no checksum file"):
        verify_checksum(path, required=True)


def test_a_manifest_that_does_not_parse_is_refused_naming_it_and_the_file(tmp_path):
    (tmp_path / "checkpoints.json").write_text("{not json")
    path = tmp_path / "m.pt"
    path.write_bytes(b"x")
    manifest = tmp_path / "checkpoints.json"
    with pytest.raises(ChecksumError, match=rf"^checksum manifest {manifest} does not parse \(.+\); refusing to load "
                                            rf"{path.resolve()}$"):
        verify_checksum(path)


def test_a_utf8_manifest_is_read_as_utf8_under_an_ascii_locale(tmp_path):
    shipped = tmp_path / "ship" / "final.zip"
    shipped.parent.mkdir()
    shipped.write_bytes(b"model")
    # the manifest also lists a checkpoint with a non-ASCII name, in raw UTF-8 (json.dumps(ensure_ascii=False)),
    # as an editor would save it
    entries = {"final.zip": sha256_file(shipped), "modèle.zip": "0" * 64}
    (tmp_path / "ship" / "checkpoints.json").write_text(json.dumps({"sha256": entries}, ensure_ascii=False),
                                                        encoding="utf-8")
    assert verify_checksum(shipped, required=True)  # under this process's (UTF-8) locale
    code = textwrap.dedent("""
        import locale, sys
        from navzoo.core.atomic import verify_checksum
        assert locale.getpreferredencoding(False).lower() in ("ascii", "ansi_x3.4-1968"), locale.getpreferredencoding()
        print(verify_checksum(sys.argv[1], required=True))
    """)
    env = {**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONCOERCECLOCALE": "0", "PYTHONUTF8": "0",
           "PYTHONPATH": os.path.dirname(os.path.dirname(navzoo.__file__))}
    proc = subprocess.run([sys.executable, "-X", "utf8=0", "-c", code, str(shipped)], capture_output=True, text=True,
                          env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True"


def test_stale_temporaries_removed_by_another_cleaner_first_are_passed_over(tmp_path, monkeypatch):
    for name in (".a.json.x1.tmp", ".b.json.x2.tmp"):
        (tmp_path / name).write_text("half")
    keep = tmp_path / "a.json"
    keep.write_text("{}")
    real_is_file = Path.is_file

    def is_file_then_gone(self):
        ok = real_is_file(self)
        if ok and self.name.startswith(".a.json"):
            os.unlink(self)  # another process cleans it up right after our check
        return ok

    monkeypatch.setattr(Path, "is_file", is_file_then_gone)
    removed = remove_stale_temporaries(tmp_path)
    assert sorted(p.name for p in removed) == [".a.json.x1.tmp", ".b.json.x2.tmp"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_the_first_stop_signal_is_only_recorded():
    request = StopRequest()
    try:
        request(signal.SIGTERM, None)
    except KeyboardInterrupt:  # pragma: no cover - the failure being tested for
        pytest.fail("the first signal must not raise")
    assert request.requested and request.signum == signal.SIGTERM and request.exit_code == 143
    assert StopRequest().name == "" and not StopRequest().requested
    with pytest.raises(KeyboardInterrupt, match=r"^signal 2 \(second\)$"):
        request(signal.SIGINT, None)
