"""Issue 39's lineage survives the refactors: `models/jaxon-all-gaits` (its committed checkpoint,
config and metrics) resumed for two iterations under today's code continues exactly as it did
under the code of commit efc8677 (stop 47; the checkpoint: iteration 22,779, stop 46's segment
D), which also continued the previous checkpoint (iteration 20,238) exactly as the code that
trained it, d024cd5, had (tests/data/all_gaits_resume_golden.json; identical to the last bit
when recorded).

The resume is the lineage's own config (256 environments, its reference mix, DC motors, the
critic's 100,000-transition buffer refilled by the checkpoint's policy) on a small dataset
retargeted here: a walk, a run and the synthesised stand, one clip of each label of the mix.
Record the golden numbers again with the code of a commit (only when a change of behaviour is
intended and said so):

    git worktree add /tmp/old COMMIT
    PYTHONPATH=/tmp/old python tests/test_lineage_resume.py tests/data/all_gaits_resume_golden.json
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import torch

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "models/jaxon-all-gaits"
GOLDEN = ROOT / "tests/data/all_gaits_resume_golden.json"
CLIPS = ("cmu_02_01_walk.bvh", "cmu_09_03_run.bvh")
MORE = 2  # iterations past the checkpoint's
#: Metrics that the physics and the learning decide (not the wall clock).
KEYS = ("episode_length", "vel_x_abs_err", "ppo/kl", "ppo/value_loss", "ppo/surrogate",
        "ppo/entropy", "ppo/lr", "reward/style_reward", "critic/heldout_auc", "critic/d_ref_mean",
        "critic/d_gen_mean")


def _hmimic(*args: str) -> None:
    """The CLI as a user runs it: the lineage's compiled PPO loss included (the test session
    disables TorchDynamo for speed; eager and compiled losses differ in the last bits)."""
    env = {k: v for k, v in os.environ.items() if k != "TORCHDYNAMO_DISABLE"}
    subprocess.run([sys.executable, "-m", "hmimic.cli.main", *args], check=True, env=env,
                   stdout=subprocess.DEVNULL)


def _checksums(state: dict) -> dict[str, list[float]]:
    """Sum and sum of squares (float64) of every tensor of the actor-critic and motion critic."""
    out = {}
    for part in ("ac", "critic"):
        for name, t in sorted(state[part].items()):
            a = t.detach().double()
            out[f"{part}.{name}"] = [float(a.sum()), float((a * a).sum())]
    return out


def resume_numbers(work: Path, data_dir: Path) -> dict:
    """Retarget the small dataset, resume a copy of the kept run MORE iterations, read back."""
    _hmimic("retarget", *(str(data_dir / "mocap" / c) for c in CLIPS), "-o", str(work / "data"),
            "--keep-flagged", "--set", "filmstrip=false")
    run = work / "run"
    run.mkdir()
    for f in ("checkpoint.pt", "config.json", "metrics.parquet"):
        shutil.copy(KEPT / f, run / f)
    start = int(torch.load(run / "checkpoint.pt", weights_only=False)["iteration"])
    _hmimic("train", "--index", str(work / "data/index.json"), "-o", str(run), "--resume",
            "--iterations", str(MORE))
    m = pd.read_parquet(run / "metrics.parquet")
    new = m[m["iteration"] > start]
    state = torch.load(run / "checkpoint.pt", weights_only=False)
    return {"iterations": new["iteration"].tolist(), "samples": int(state["samples"]),
            "metrics": {k: new[k].tolist() for k in KEYS if k in new},
            "checksums": _checksums(state)}


def test_the_all_gaits_lineage_resumes_as_it_did(data_dir, tmp_path):
    g = json.loads(GOLDEN.read_text())
    now = resume_numbers(tmp_path, data_dir)
    assert now["iterations"] == g["iterations"] and now["samples"] == g["samples"]
    assert sorted(now["metrics"]) == sorted(g["metrics"])
    for k, v in g["metrics"].items():
        np.testing.assert_allclose(now["metrics"][k], v, rtol=1e-6, atol=1e-9, err_msg=k)
    assert sorted(now["checksums"]) == sorted(g["checksums"])
    for k, v in g["checksums"].items():
        np.testing.assert_allclose(now["checksums"][k], v, rtol=1e-6, atol=1e-9, err_msg=k)


if __name__ == "__main__":
    import tempfile

    data = Path(os.environ.get("HMIMIC_DATA", ROOT.parent / "shared/data"))
    with tempfile.TemporaryDirectory() as tmp:
        numbers = resume_numbers(Path(tmp), data)
    Path(sys.argv[1]).write_text(json.dumps(numbers, indent=1) + "\n")
    print(f"{sys.argv[1]}: iterations {numbers['iterations']}, samples {numbers['samples']}")
