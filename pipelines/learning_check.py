"""Compare training runs at equal samples: a markdown table of episode length, forward-speed
error, value loss, style reward and critic accuracy, averaged over a window of iterations.

    .venv/bin/python pipelines/learning_check.py RUN_A RUN_B [...] [--at 3e6] [--window 25]

A run is a run folder (its metrics.parquet) or a metrics Parquet file. Every run is cut at the
smallest sample count they all reached (or --at), so the rows compare equal budgets."""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

COLUMNS = {"episode_length": "episode [steps]", "vel_x_abs_err": "|vx err| [m/s]",
           "ppo/value_loss": "value loss", "reward/style_reward": "r^S mean",
           "critic/accuracy": "critic acc"}


def _metrics(path: Path) -> pd.DataFrame:
    return pd.read_parquet(path / "metrics.parquet" if path.is_dir() else path)


def table(runs: list[Path], at: float | None, window: int) -> str:
    data = {r: _metrics(r) for r in runs}
    budget = at or min(float(m["samples"].iloc[-1]) for m in data.values())
    lines = [f"equal budget: {budget / 1e6:.2f} M samples; mean of the last {window} iterations "
             "up to it", "", "| run | iterations | " + " | ".join(COLUMNS.values()) + " |",
             "|---|---|" + "---|" * len(COLUMNS)]
    for r, m in data.items():
        cut = m[m["samples"] <= budget]
        w = cut.tail(window)
        cells = [f"{w[k].mean():.3g}" if k in w else "-" for k in COLUMNS]
        lines.append(f"| {r.name} | {int(cut['iteration'].iloc[-1])} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--at", type=float, default=None, help="sample budget (default: common)")
    ap.add_argument("--window", type=int, default=25)
    a = ap.parse_args()
    print(table(a.runs, a.at, a.window))


if __name__ == "__main__":
    main()
