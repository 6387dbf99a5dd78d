"""`make gpu-check`: what one GPU gives hmimic, in at most about 5 minutes, offline (issue 42).

    python pipelines/gpu_check.py --out benchmarks/gpu/HOST.json [--device cuda] [--quick]

Parts, each written to the JSON as soon as it finishes (a part that fails records its error
and the next one runs):
1. `bench sim --backend warp` for JAXON and G1 at 1,024, 4,096 and 8,192 environments (env
   policy steps/s, bare Warp stepping, and C MuJoCo on every CPU core of the machine);
2. `bench train` at the demo and paper presets with the networks on the GPU (samples/s, update
   time per sample; C MuJoCo physics: the trainer's randomised physics is CPU-only so far);
3. 2 minutes of training the all-gaits config on the GPU (samples/s, episode length).
`--quick` (the CPU check of this script): 8 environments, Warp's CPU device, seconds only.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def _write(out: Path, res: dict[str, Any]) -> None:
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(res, indent=1, default=str) + "\n")
    tmp.replace(out)


def _part(res: dict[str, Any], out: Path, name: str, fn) -> None:
    t0 = time.perf_counter()
    try:
        res[name] = {"result": fn()}
    except Exception as e:  # noqa: BLE001 - record it, go on with the next part
        res[name] = {"error": f"{type(e).__name__}: {e}", "trace": traceback.format_exc()[-2000:]}
    res[name]["seconds"] = round(time.perf_counter() - t0, 1)
    _write(out, res)
    print(f"{name}: {res[name].get('error', 'done')} ({res[name]['seconds']} s)", flush=True)


def _machine() -> dict[str, Any]:
    import torch

    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    return {"host": platform.node(), "cpu": platform.processor() or platform.machine(),
            "cpu_cores": os.cpu_count(), "gpu": gpu, "torch": torch.__version__,
            "python": sys.version.split()[0], "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                         time.gmtime())}


def _sim(device: str, sizes: list[int], seconds: float) -> list[dict[str, Any]]:
    from hmimic.stages._robot import resolve_robot
    from hmimic.stages.bench import bench_sim

    rows = []
    for robot in ("jaxon", "g1"):
        for n in sizes:
            r = bench_sim(resolve_robot(robot), n, seconds, rounds=3, backend="warp",
                          device=device)
            rows.append({"robot": robot} | {k: v for k, v in r.items()
                                            if k != "rates_per_round"})
    return rows


def _train(device: str, index: Path, quick: bool) -> list[dict[str, Any]]:
    from hmimic.stages.bench import bench_train

    rows = []
    for preset in ("demo", "paper"):
        r = bench_train(None, index, iterations=1 if quick else 3,
                        num_envs=8 if quick else None, preset=preset, rounds=1 if quick else 2,
                        sets={"runner": {"device": device}})
        rows.append(r)
    return rows


def _all_gaits(device: str, index: Path, seconds: float, quick: bool) -> dict[str, Any]:
    import pandas as pd

    from hmimic.stages.train import resolve_config, run_train

    cfg = resolve_config("demo", ROOT / "pipelines/configs/jaxon-all-gaits.yaml",
                         {"env": {"num_envs": 8}} if quick else {},
                         {"runner": {"device": device}})
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        res = run_train(out, cfg, None, index, 10**6, False, max_hours=seconds / 3600)
        df = pd.read_parquet(out / "metrics.parquet")
    return {"iterations": res["iterations"], "samples": res["samples"],
            "samples_per_s_learning": res["samples_per_s_learning"],
            "episode_length_last": float(df["episode_length"].iloc[-1]),
            "num_envs": cfg.env.num_envs, "device": device}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--index", type=Path, default=ROOT / "data/processed/retarget/index.json")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    res: dict[str, Any] = {"schema": {"name": "hmimic.gpu_check", "version": 1},
                           "machine": _machine(), "device": a.device, "quick": a.quick}
    _write(a.out, res)
    sizes, secs = ([8], 1.0) if a.quick else ([1024, 4096, 8192], 4.0)
    _part(res, a.out, "bench_sim_warp", lambda: _sim(a.device, sizes, secs))
    _part(res, a.out, "bench_train", lambda: _train(a.device, a.index, a.quick))
    _part(res, a.out, "train_all_gaits", lambda: _all_gaits(a.device, a.index,
                                                             10.0 if a.quick else 120.0, a.quick))


if __name__ == "__main__":
    main()
