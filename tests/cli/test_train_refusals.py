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


def test_command_line_mistakes_are_one_line_naming_the_flag() -> None:
    """The console entry point (hmimic.cli.main:run): `--envs 0` reads the same on every
    command that takes it, one line naming the flag the user typed, exit code 2."""
    import subprocess
    import sys

    for args in (["train", "--envs", "0"], ["bench", "sim", "--envs", "0"],
                 ["bench", "train", "--envs", "0"], ["evaluate", "x", "--envs", "0"]):
        p = subprocess.run([sys.executable, "-c", "from hmimic.cli.main import run; run()",
                            *args], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2, (args, p.stderr)
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: Invalid value for '--envs'"), \
            (args, p.stderr)
    p = subprocess.run([sys.executable, "-c", "from hmimic.cli.main import run; run()",
                        "data"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Usage" in p.stdout + p.stderr  # a bare group shows its help
