"""The gait protocol reads the clips of the robot it evaluates: by default the dataset index the
run trained on, and an index of another robot is a one-line error (exit 2), not a traceback."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from typer.testing import CliRunner

from hmimic.cli.main import app
from hmimic.stages.evaluate import DEFAULT_INDEX, gait_index

G1_RUN = Path(__file__).resolve().parents[2] / "models/g1-walk-clock"


def _copy_run(tmp_path: Path, index_path: str) -> Path:
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(G1_RUN / "checkpoint.pt", run / "checkpoint.pt")
    saved = json.loads((G1_RUN / "config.json").read_text())
    saved["meta"]["inputs"]["index"]["path"] = index_path
    (run / "config.json").write_text(json.dumps(saved))
    return run


def test_default_is_the_index_the_run_trained_on(tmp_path):
    idx = tmp_path / "g1-index.json"
    idx.write_text("{}")
    assert gait_index(_copy_run(tmp_path, str(idx)), None) == idx
    assert gait_index(tmp_path / "run", tmp_path / "other.json") == tmp_path / "other.json"


def test_missing_trained_index_falls_back_to_the_default(tmp_path):
    assert gait_index(_copy_run(tmp_path, str(tmp_path / "gone.json")), None) == DEFAULT_INDEX


def test_index_of_another_robot_is_refused(retargeted, tmp_path):
    res = CliRunner().invoke(app, ["evaluate", str(G1_RUN), "--protocol", "gait", "--index",
                                   str(retargeted), "-o", str(tmp_path / "rep")])
    assert res.exit_code == 2, res.output
    assert "retargeted to robot 'JAXON_JVRC'" in res.output and "'unitree_g1'" in res.output
    assert str(retargeted) in res.output
    assert "Traceback" not in res.output
    assert not (tmp_path / "rep" / "summary.json").exists()
