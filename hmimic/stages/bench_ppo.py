"""Stage `bench ppo`: hmimic's algorithm object (the code the humanoid trainer runs) against
stable-baselines3's PPO on gymnasium MuJoCo tasks, same rollout settings, several seeds, the
mean deterministic return every `eval_every` samples, wall and CPU time.

Shared settings (the issue's): 8 envs x 256 steps per rollout, 10 epochs x 32 minibatches,
gamma 0.99, lambda 0.95, clip 0.2, learning rate 3e-4 fixed, no entropy bonus, [64, 64] networks
for both. Each run is a subprocess with one torch thread, `jobs` at a time. `variants` name
hmimic config overrides (e.g. value_clip=None) to measure one change at a time."""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.errors import HmimicError
from hmimic.io.artifacts import make_meta, write_json
from hmimic.stages._files import save_fig, save_table

ROLLOUT: dict[str, Any] = {"num_envs": 8, "steps_per_env": 256, "epochs": 10, "minibatches": 32,
                           "gamma": 0.99, "lam": 0.95, "clip": 0.2, "learning_rate": 3e-4}


def _gym():
    try:
        import gymnasium as gym
    except ImportError:
        raise HmimicError("bench ppo needs gymnasium and stable-baselines3: "
                          "pip install 'hmimic[bench]'") from None
    return gym


class GymVector:
    """gymnasium's SyncVectorEnv (same-step autoreset) as a hmimic VectorTask."""

    def __init__(self, task: str, n: int, seed: int):
        gym = _gym()
        self.env = gym.vector.SyncVectorEnv([lambda: gym.make(task) for _ in range(n)],
                                            autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
        self.num_envs, self.seed = n, seed
        space = self.env.single_action_space
        self.low, self.high = space.low.astype(np.float64), space.high.astype(np.float64)
        self.obs_dim = int(np.prod(self.env.single_observation_space.shape))

    def reset(self) -> np.ndarray:
        return self.env.reset(seed=self.seed)[0].astype(np.float64)

    def step(self, actions: np.ndarray):
        obs, r, term, trunc, info = self.env.step(actions.astype(np.float32))
        final = obs.astype(np.float64).copy()
        done = term | trunc
        if done.any() and "final_obs" in info:
            for i in np.flatnonzero(done):
                final[i] = info["final_obs"][i]
        return obs.astype(np.float64), r.astype(np.float64), term, trunc, final


def evaluate(task: str, policy, episodes: int, seed: int) -> float:
    """Mean return of deterministic episodes (seeds seed, seed + 1, ...)."""
    env = _gym().make(task)
    total = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        ret, done = 0.0, False
        while not done:
            obs, r, term, trunc, _ = env.step(policy(obs))
            ret, done = ret + float(r), bool(term or trunc)
        total.append(ret)
    env.close()
    return float(np.mean(total))


def _run_hmimic(task: str, seed: int, steps: int, every: int, episodes: int,
                overrides: dict[str, Any]) -> list[dict[str, Any]]:
    from hmimic.rl.algorithm import AmpPpo
    from hmimic.rl.config import TrainConfig, nest_flat
    from hmimic.rl.vec_loop import learn_vector_task
    from hmimic.stages._config import merge

    r = ROLLOUT
    base = nest_flat({
        "seed": seed, "steps_per_env": r["steps_per_env"], "epochs": r["epochs"],
        "minibatches": r["minibatches"], "gamma": r["gamma"], "lam": r["lam"],
        "clip": r["clip"], "learning_rate": r["learning_rate"], "desired_kl": None,
        "entropy_coef": 0.0, "actor_hidden": (64, 64), "critic_hidden": (64, 64),
        "init_std": 1.0, "torch_threads": 1, "inference_threads": 1})
    cfg = TrainConfig.model_validate(merge(base, nest_flat(overrides)))
    venv = GymVector(task, r["num_envs"], seed)
    alg = AmpPpo(cfg, venv.obs_dim, len(venv.low), venv.num_envs)
    rows: list[dict[str, Any]] = []
    t0, c0, next_eval = time.perf_counter(), time.process_time(), every

    def each(done: int, m: dict[str, float]) -> None:
        nonlocal next_eval
        if done >= next_eval or done >= steps:
            pol = lambda o: np.clip(alg.policy(o[None])[0], venv.low, venv.high)  # noqa: E731
            rows.append({"samples": done, "return": evaluate(task, pol, episodes, 10_000 + seed),
                         "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                         "value_loss": m.get("ppo/value_loss")})
            next_eval += every
    learn_vector_task(alg, venv, steps, venv.low, venv.high, each)
    return rows


def _run_sb3(task: str, seed: int, steps: int, every: int, episodes: int) -> list[dict[str, Any]]:
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.env_util import make_vec_env
    except ImportError:
        raise HmimicError("bench ppo needs stable-baselines3: pip install 'hmimic[bench]'"
                          ) from None
    r = ROLLOUT
    env = make_vec_env(task, n_envs=r["num_envs"], seed=seed)
    batch = r["num_envs"] * r["steps_per_env"] // r["minibatches"]
    model = PPO("MlpPolicy", env, n_steps=r["steps_per_env"], batch_size=batch,
                n_epochs=r["epochs"], gamma=r["gamma"], gae_lambda=r["lam"],
                clip_range=r["clip"], learning_rate=r["learning_rate"], seed=seed,
                device="cpu", verbose=0)
    rows: list[dict[str, Any]] = []
    t0, c0, next_eval = time.perf_counter(), time.process_time(), every
    per = r["num_envs"] * r["steps_per_env"]
    while model.num_timesteps < steps:
        model.learn(per, reset_num_timesteps=False)
        done = model.num_timesteps
        if done >= next_eval or done >= steps:
            pol = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
            rows.append({"samples": done, "return": evaluate(task, pol, episodes, 10_000 + seed),
                         "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
                         "value_loss": model.logger.name_to_value.get("train/value_loss")})
            next_eval += every
    return rows


def run_one(job: dict[str, Any]) -> list[dict[str, Any]]:
    """One (task, algorithm, variant, seed) run, in its own process with one torch thread."""
    import torch

    torch.set_num_threads(1)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    args = (job["task"], job["seed"], job["steps"], job["every"], job["episodes"])
    rows = (_run_sb3(*args) if job["algo"] == "sb3"
            else _run_hmimic(*args, job.get("overrides", {})))
    keys = ("task", "algo", "variant", "seed")
    return [{k: job[k] for k in keys} | r for r in rows]


def summarize(df: pd.DataFrame) -> pd.DataFrame:
    """Per task and algorithm/variant at the last evaluation: median, min, max over seeds."""
    last = df.loc[df.groupby(["task", "algo", "variant", "seed"])["samples"].idxmax()]
    g = last.groupby(["task", "algo", "variant"])
    out = g["return"].agg(["median", "min", "max", "count"]).reset_index()
    out["samples"] = g["samples"].max().values
    out["wall_s_median"] = g["wall_s"].median().values
    out["cpu_s_median"] = g["cpu_s"].median().values
    sb3 = out[out["algo"] == "sb3"].set_index("task")["median"]
    out["ratio_to_sb3"] = [m / sb3[t] if t in sb3 and sb3[t] else np.nan
                           for t, m in zip(out["task"], out["median"], strict=True)]
    return out


def run_bench_ppo(out: Path, tasks: list[str], algos: list[str], seeds: int, steps: int,
                  every: int, episodes: int, variants: dict[str, dict[str, Any]], jobs: int,
                  progress=None) -> dict[str, Any]:
    """All runs (each row of results.parquet is one evaluation), a summary table and a plot;
    finished runs already in `out/runs/` are reused (the bench can be resumed)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "runs").mkdir(exist_ok=True)
    todo = []
    for task in tasks:
        for algo in algos:
            for name, over in (variants.items() if algo == "hmimic" else [("sb3", {})]):
                for s in range(seeds):
                    todo.append({"task": task, "algo": algo, "variant": name, "seed": s,
                                 "steps": steps, "every": every, "episodes": episodes,
                                 "overrides": over})
    rows: list[dict[str, Any]] = []
    pending = []
    for job in todo:
        f = out / "runs" / f"{job['task']}_{job['variant']}_{job['seed']}_{steps}.json"
        if f.is_file():
            rows += json.loads(f.read_text())
        else:
            pending.append((job, f))
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        for (job, f), res in zip(pending, pool.map(run_one, [j for j, _ in pending]),
                                 strict=True):
            write_json(f, res)
            rows += res
            if progress:
                progress(job, res[-1])
    df = pd.DataFrame(rows)
    table = summarize(df)
    files = [save_table(df, out / "results.parquet"), save_table(table, out / "summary.parquet"),
             save_fig(_curves(df), out / "curves.png")]
    summary = {"table": json.loads(table.to_json(orient="records")), "files": files,
               "meta": make_meta({"tasks": tasks, "algos": algos, "seeds": seeds,
                                  "steps": steps, "every": every, "episodes": episodes,
                                  "variants": variants, "rollout": ROLLOUT}, {})}
    write_json(out / "summary.json", summary)
    return summary


def _curves(df: pd.DataFrame):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = sorted(df["task"].unique())
    fig, axes = plt.subplots(1, len(tasks), figsize=(6 * len(tasks), 4), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        d = df[df["task"] == task]
        for name, g in d.groupby("variant"):
            piv = g.pivot_table(index="samples", columns="seed", values="return")
            x = piv.index.to_numpy() / 1000
            ax.plot(x, piv.median(axis=1), label=f"{name} (median)")
            ax.fill_between(x, piv.min(axis=1), piv.max(axis=1), alpha=0.2)
        ax.set_title(task)
        ax.set_xlabel("samples [k]")
        ax.set_ylabel("deterministic return (10 episodes)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
