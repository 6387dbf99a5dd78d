"""`hmimic train --nproc 2` (torchrun --standalone, gloo, 2 ranks of 4 environments on CPU):
rank 0 writes the run, every rank's own state gathered beside the checkpoint; the ranks' networks
and normalisers stay identical; a run stopped after 2 iterations and resumed for 2 more ends
exactly where one that ran 4 does (issue 42)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import torch

TINY = ["--envs", "4", "--set", "runner.steps_per_env=4", "--set", "policy.actor_hidden=[16]",
        "--set", "policy.critic_hidden=[16]", "--set", "critic.hidden=[16]",
        "--set", "critic.batch=16", "--set", "critic.buffer_size=1000",
        "--set", "runner.compile=false", "--set", "env.nthread=0",
        "--set", "runner.torch_threads=1", "--set", "runner.inference_threads=1",
        "--set", "runner.checkpoint_every=2"]


def _train(index, out, *extra: str, nproc: int = 2, rc: int = 0) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("WORLD_SIZE", "RANK")}
    res = subprocess.run([sys.executable, "-m", "hmimic", "train", "--nproc", str(nproc),
                          "--index", str(index), *TINY, "-o", str(out), *extra],
                         capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == rc, res.stdout[-2000:] + res.stderr[-3000:]
    return res


def test_two_ranks_train_as_one_run_and_resume_exactly(retargeted, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    ran = _train(retargeted, a, "--iterations", "4")
    assert ran.stdout.count("4 iterations, 128 samples") == 1  # rank 0 alone speaks
    _train(retargeted, b, "--iterations", "2")
    _train(retargeted, b, "--iterations", "2", "--resume")
    sa, sb = (torch.load(r / "checkpoint.pt", weights_only=False) for r in (a, b))
    assert sa["iteration"] == sb["iteration"] == 4 and sa["world"] == 2
    assert sa["samples"] == 4 * 2 * 4 * 4  # iterations x ranks x envs x steps
    for k, v in sa["ac"].items():
        assert torch.equal(v, sb["ac"][k]), k
    ra, rb = (torch.load(r / "checkpoint.ranks.pt", weights_only=False)["ranks"]
              for r in (a, b))
    assert ra[0]["checksum"] == ra[1]["checksum"]  # the same networks on both ranks
    assert not np.array_equal(ra[0]["obs"], ra[1]["obs"])  # each rank its own environments
    for r in range(2):
        np.testing.assert_array_equal(ra[r]["obs"], rb[r]["obs"])
        assert ra[r]["checksum"] == rb[r]["checksum"]
    ma, mb = (pd.read_parquet(r / "metrics.parquet") for r in (a, b))
    keep = [c for c in ma.columns if not c.endswith("_s") and "per_s" not in c]
    pd.testing.assert_frame_equal(ma[keep], mb[keep])
    # resumed on another number of ranks: refused in one line, naming the run's
    bad = _train(retargeted, b, "--iterations", "1", "--resume", nproc=1, rc=2)
    assert "trained on 2 rank(s); resume it with --nproc 2" in bad.stderr + bad.stdout
    assert "Traceback" not in bad.stderr
