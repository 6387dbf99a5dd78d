"""`hmimic train` refuses a bad run folder in one line, before the config line and the progress
bar (issue 40): a resume without a checkpoint, a new run over an existing one."""

from __future__ import annotations

from typer.testing import CliRunner

from hmimic.cli.main import app


def test_refusals_come_first(tmp_path) -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["train", "--resume", "-o", str(tmp_path / "none")])
    assert res.exit_code == 2 and "--resume: no checkpoint in" in res.output
    assert "train it" not in res.output and "reference mix" not in res.output
    (tmp_path / "run").mkdir()
    (tmp_path / "run/checkpoint.pt").write_bytes(b"x")
    res = runner.invoke(app, ["train", "-o", str(tmp_path / "run")])
    assert res.exit_code == 2 and "already holds a run" in res.output
    assert "train it" not in res.output and "reference mix" not in res.output
    assert len(res.output.strip().splitlines()) == 1
