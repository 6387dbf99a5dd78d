"""SIGKILL at seeded random moments, then continue: train --resume from the last checkpoint
(every artifact loadable, metrics without gaps or duplicates, no temporaries left), and
retarget of several clips (finished clips kept, the rest redone, no .tmp left)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

TINY = ["--num-envs", "4", "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[8]",
        "--set",
        "policy.critic_hidden=[8]", "--set", "critic.hidden=[8]", "--set", "critic.batch=8",
        "--set", "runner.checkpoint_every=1", "--set", "critic.buffer_size=1000", "--set",
        "runner.compile=false"]


def _hmimic(*args: str) -> list[str]:
    return [sys.executable, "-m", "hmimic.cli.main", *args]


def _kill_when(cmd: list[str], ready, delay_s: float, timeout_s: float = 300) -> bool:
    """Start `cmd`, wait until `ready()` holds, sleep `delay_s`, SIGKILL; False when the
    command finished first. The wait is long: on a loaded machine (a training run beside the
    tests) the first checkpoint took over 60 s to appear; unloaded it takes seconds."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + timeout_s
    while not ready() and p.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    if p.poll() is None and not ready():
        p.kill()
        p.wait()
        raise AssertionError(f"{cmd[3]} wrote nothing to wait for in {timeout_s} s")
    time.sleep(delay_s)
    if p.poll() is not None:
        return False
    p.send_signal(signal.SIGKILL)
    p.wait()
    return True


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob(".*.tmp*") if p.is_file()]


def test_train_survives_five_kills_and_resumes_without_gaps(retargeted, tmp_path):
    out, rng, kills = tmp_path / "run", np.random.default_rng(7), 0
    base = _hmimic("train", "--index", str(retargeted), "-o", str(out), "--iterations", "400",
                   *TINY)
    for _ in range(5):
        resume = ["--resume"] if (out / "checkpoint.pt").is_file() else []
        kills += _kill_when(base + resume, lambda: (out / "metrics.parquet").is_file(),
                            float(rng.uniform(0.0, 1.5)))
        state = torch.load(out / "checkpoint.pt", weights_only=False)  # loadable after a kill
        its = list(pd.read_parquet(out / "metrics.parquet")["iteration"])
        assert its[0] == 1 and state["iteration"] <= its[-1] <= state["iteration"] + 1
    assert kills == 5
    done = subprocess.run(_hmimic("train", "--index", str(retargeted), "-o", str(out),
                                  "--iterations", "3", "--resume", *TINY), capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    state = torch.load(out / "checkpoint.pt", weights_only=False)
    its = list(pd.read_parquet(out / "metrics.parquet")["iteration"])
    assert its == list(range(1, state["iteration"] + 1))  # no gap, no duplicate
    assert not _temporaries(out) and not (out / ".hmimic.lock").exists()


def test_retarget_killed_keeps_finished_clips_and_redoes_the_rest(clips, urdf, tmp_path):
    out = tmp_path / "retarget"
    some = clips[:4]
    cmd = _hmimic("retarget", *map(str, some), "--robot", str(urdf), "-o", str(out),
                  "--keep-flagged")
    assert _kill_when(cmd, lambda: any(out.glob("*.parquet")), 0.2)
    finished = {p.name: p.stat().st_mtime_ns for p in out.glob("*.parquet")}
    assert finished and not (out / "index.json").exists()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr
    for name, mtime in finished.items():  # up to date: kept, not redone
        assert (out / name).stat().st_mtime_ns == mtime, name
    assert {f"{c.stem}.parquet" for c in some} <= {p.name for p in out.glob("*.parquet")}
    assert (out / "index.json").is_file() and not _temporaries(out)
