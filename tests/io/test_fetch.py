"""`hmimic data fetch` against a local HTTP server on 127.0.0.1 serving the shared data."""

from __future__ import annotations

import functools
import hashlib
import http.server
import shutil
import threading
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.io.artifacts import sha256_file
from hmimic.io.fetch import derive_excerpt, load_manifest


@pytest.fixture()
def serve():
    servers = []

    def start(root: Path) -> str:
        handler = functools.partial(_QuietHandler, directory=str(root))
        srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=srv.serve_forever, daemon=True).start()
        servers.append(srv)
        return f"http://127.0.0.1:{srv.server_address[1]}"

    yield start
    for s in servers:
        s.shutdown()
        s.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep test output clean
        pass


def test_manifest_matches_the_shared_data(data_dir):
    entries = load_manifest()
    assert len(entries) >= 40
    for e in entries:
        assert sha256_file(data_dir / e["dest"]) == e["sha256"], e["dest"]
        assert len(e["commit"]) == 40 and e["url"].startswith("https://")


def test_fetch_from_local_mirror_verifies_every_file(data_dir, tmp_path, serve):
    url = serve(data_dir)
    dest = tmp_path / "raw"
    res = CliRunner().invoke(app, ["data", "fetch", "--dest", str(dest), "--mirror", url])
    assert res.exit_code == 0, res.output
    for e in load_manifest():
        assert sha256_file(dest / e["dest"]) == e["sha256"]
    listed = CliRunner().invoke(app, ["data", "list", "--data-dir", str(dest)])
    assert "CC BY-SA 4.0" in listed.output and "mass_run.bvh" in listed.output
    again = CliRunner().invoke(app, ["data", "fetch", "--dest", str(dest), "--mirror", url])
    assert "0 downloaded" in again.output


def test_fetch_refuses_a_tampered_file_and_leaves_nothing(data_dir, tmp_path, serve):
    mirror = tmp_path / "mirror"
    shutil.copytree(data_dir, mirror)
    victim = mirror / "mocap/mass_run.bvh"
    victim.write_text(victim.read_text().replace("Frame Time", "Frame  Time", 1))
    dest = tmp_path / "raw"
    res = CliRunner().invoke(app, ["data", "fetch", "--dest", str(dest), "--mirror",
                                   serve(mirror)])
    assert res.exit_code == 2
    assert "mocap/mass_run.bvh" in res.output and "does not match" in res.output
    assert not (dest / "mocap/mass_run.bvh").exists()
    assert not list(dest.rglob("*.tmp")) and not list(dest.rglob(".*.tmp"))


def test_unreachable_origin_is_a_clear_error(tmp_path):
    res = CliRunner().invoke(app, ["data", "fetch", "--dest", str(tmp_path),
                                   "--mirror", "http://127.0.0.1:9"])
    assert res.exit_code == 2 and "download failed" in res.output


DERIVED = [e for e in load_manifest() if "derive" in e]


def _fake_row(real: str) -> str:
    """A row of the same width as `real` that no excerpt's first_row_prefix matches."""
    return " ".join(["123.4567"] + ["0.0000"] * (len(real.split()) - 1))


def _mirror_source(excerpt: bytes, step: int) -> bytes:
    """A source the excerpt could have been cut from, as the CMU mirror writes it: the same
    header, the excerpt's rows `step` apart among fake ones (from the second row on, like the
    takes whose row 1 is a T-pose), the original 120 fps Frame Time, CRLF on most lines, LF on
    every 7th and a lone CR on one."""
    lines = excerpt.decode("latin-1").split("\n")[:-1]
    i_frames = next(i for i, ln in enumerate(lines) if ln.startswith("Frames:"))
    real = lines[i_frames + 2:]
    fake = _fake_row(real[0])
    rows = [fake]
    for r in real:
        rows += [r] + [fake] * (step - 1)
    rows += [fake] * (step + 1)
    out = lines[:i_frames] + [f"Frames: {len(rows)}", "Frame Time: .0083333"] + rows
    ends = ["\n" if i % 7 == 6 else "\r\n" for i in range(len(out))]
    ends[len(out) // 2] = "\r"
    return "".join(ln + end for ln, end in zip(out, ends, strict=True)).encode("latin-1")


@pytest.mark.parametrize("entry", DERIVED, ids=[e["dest"] for e in DERIVED])
def test_derive_excerpt_reproduces_the_excerpt_from_a_crlf_source(data_dir, entry):
    excerpt = (data_dir / entry["dest"]).read_bytes()
    source = _mirror_source(excerpt, entry["derive"]["step"])
    assert b"\r\n" in source and excerpt.count(b"\n") < source.count(b"\n")
    derived = derive_excerpt(source, entry["derive"])
    assert derived == excerpt
    assert hashlib.sha256(derived).hexdigest() == entry["sha256"]


def test_derive_excerpt_normalises_crlf_and_lone_cr():
    source = (b"HIERARCHY\r\nROOT Hips\r{\r\n}\nMOTION\r\nFrames: 5\r\nFrame Time: .01\r\n"
              b"0 1 2\r\n1 1 2\r\n2 1 2\r3 1 2\n4 1 2\r\n")
    spec = {"kind": "bvh_excerpt", "first_row_prefix": "1 ", "step": 2, "count": 2,
            "frame_time": ".02"}
    assert derive_excerpt(source, spec) == (b"HIERARCHY\nROOT Hips\n{\n}\nMOTION\nFrames: 2\n"
                                            b"Frame Time: .02\n1 1 2\n3 1 2\n")
