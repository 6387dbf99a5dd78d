"""One writer per output folder (a lock naming its holder, stale locks of dead processes taken
over, temporaries of killed runs cleaned), and read-only or full disks as one-line errors that
leave nothing partial (the OS errors are injected: CI runs as root)."""

from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.errors import HmimicError
from hmimic.io.artifacts import OutputError, write_json
from hmimic.io.locks import LOCK_NAME, output_lock

HOLD = ("import sys, time; from pathlib import Path; from hmimic.io.locks import output_lock\n"
        "with output_lock(Path(sys.argv[1]), 'test holder'):\n"
        "    print('held', flush=True); time.sleep(60)\n")


def test_a_second_writer_of_a_folder_refuses_with_the_holder_named(walk_bvh, urdf, tmp_path):
    out = tmp_path / "retarget"
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(out)], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        res = CliRunner().invoke(app, ["retarget", str(walk_bvh), "--robot", str(urdf), "-o",
                                       str(out), "--stand-seconds", "0"])
        assert res.exit_code == 2, res.output
        msg = " ".join(res.output.split())
        assert "another hmimic is writing here" in msg and f"pid {holder.pid}" in msg
        assert "test holder" in msg and "Traceback" not in res.output
        assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]  # nothing written
    finally:
        holder.kill()
        holder.wait()


def test_a_stale_lock_is_taken_over_and_killed_runs_temporaries_are_cleaned(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / LOCK_NAME).write_text(json.dumps(
        {"pid": dead.pid, "host": os.uname().nodename, "command": "train", "started": "x"}))
    left = [tmp_path / ".checkpoint.pt.ab12cd34.tmp", tmp_path / "sub" / ".a.png.zz99yy88.tmp.png"]
    left[1].parent.mkdir()
    for p in left:
        p.write_bytes(b"partial")
    keep = tmp_path / "notes.tmp.txt"
    keep.write_text("a user's file")
    with output_lock(tmp_path, "train") as removed:
        assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid()
        assert sorted(removed) == sorted(left)
    assert not (tmp_path / LOCK_NAME).exists() and keep.exists()
    assert not any(p.exists() for p in left)


def test_a_live_lock_in_the_same_process_tree_refuses(tmp_path):
    with output_lock(tmp_path, "evaluate"):
        with pytest.raises(HmimicError, match="another hmimic is writing here"):
            with output_lock(tmp_path, "evaluate"):
                pass


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS])
def test_full_or_read_only_disk_at_rename_is_one_line_and_leaves_nothing(code, tmp_path,
                                                                         monkeypatch):
    def no_space(src, dst):
        raise OSError(code, os.strerror(code))
    monkeypatch.setattr(os, "replace", no_space)
    with pytest.raises(OutputError, match="cannot write") as e:
        write_json(tmp_path / "a.json", {"x": 1})
    assert "\n" not in str(e.value) and os.strerror(code) in str(e.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EROFS])
def test_bind_on_a_bad_disk_exits_2_with_nothing_left(code, walk_bvh, urdf, tmp_path,
                                                      monkeypatch):
    real = tempfile.mkstemp

    def failing(*a, **k):
        if k.get("dir") is not None and Path(k["dir"]).resolve() == (tmp_path / "o").resolve():
            raise OSError(code, os.strerror(code))
        return real(*a, **k)
    monkeypatch.setattr(tempfile, "mkstemp", failing)
    out = tmp_path / "o" / "walk.binding.json"
    res = CliRunner().invoke(app, ["bind", str(walk_bvh), str(urdf), "-o", str(out)])
    assert res.exit_code == 2, res.output
    assert "cannot write" in res.output and "Traceback" not in res.output
    assert not out.exists() and not any((tmp_path / "o").glob("*"))


def test_lock_files_record_the_holder(tmp_path):
    t0 = time.time()
    with output_lock(tmp_path, "retarget a.bvh"):
        info = json.loads((tmp_path / LOCK_NAME).read_text())
    assert info["command"] == "retarget a.bvh" and info["pid"] == os.getpid()
    assert time.time() - t0 < 5
