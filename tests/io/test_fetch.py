"""`hmimic data fetch` against a local HTTP server on 127.0.0.1 serving the shared data."""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.io.artifacts import sha256_file
from hmimic.io.fetch import load_manifest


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
