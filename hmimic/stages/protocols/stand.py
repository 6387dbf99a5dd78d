"""`stand`: 20 s episodes under the standard random pushes; survival with its interval, steps,
falls against the no-step bound."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hmimic.eval import protocols as P
from hmimic.stages._files import json_records, save_table
from hmimic.stages._policy import evaluation_env
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import (
    bound_bins,
    bound_split,
    md_table,
    no_step_line,
    pct,
    push_falls_by_bound,
    record_video,
)
from hmimic.stages.protocols.context import Context


def run_stand(ctx: Context, out: Path, episodes: int, video: bool) -> dict[str, Any]:
    """Stand 20 s under the standard random pushes (P.STANDARD_PUSHES); environment 0 has the
    nominal physics, the others the training ranges'."""
    res = P.stand_under_pushes(evaluation_env(ctx.tp, episodes, ctx.seed,
                                              randomization=P.STANDARD_PUSHES), ctx.act)
    res["no_step"] = ctx.no_step
    res["by_bound"] = push_falls_by_bound(ctx, res["push_table"])
    res["files"] = [save_table(res["table"], out / "stand.parquet"),
                    save_table(res["push_table"], out / "stand_pushes.parquet")]
    if video:
        res["files"].append(record_video(ctx, res["recording"], out / "stand_pushes_20s.mp4"))
    return res


def _ci(r: dict[str, Any]) -> str:
    lo, hi = r["survival_ci95"]
    return f"{lo:.0%}-{hi:.0%}"


def _stand_section(r: dict[str, Any]) -> list[str]:
    t = r["table"]
    fell = t.dropna(subset=["fell_s"])
    (lo, hi), v = r["pushes"]["interval_s"], r["pushes"]["max_per_axis_m_s"]
    out = ["## Standing under pushes (`stand`)", "",
           f"{r['episodes']} episodes of {r['seconds']:g} s from the stand pose, zero command, "
           f"a random kick every {lo:g}-{hi:g} s of up to {v:g} m/s per horizontal axis "
           "(environment 0 nominal physics, the others randomised); survival = no fall.", "",
           f"**Survival: {r['survival']:.0%}** ({len(t) - len(fell)} of {len(t)}; 95 % Wilson "
           f"interval {_ci(r)}); pushes per "
           f"episode {t['pushes'].mean():.1f}; it stepped in {int((t['steps'] > 0).sum())} of "
           f"{len(t)} episodes ({t['steps'].mean():.1f} steps per episode)."]
    if "no_step" in r:
        share = r["no_step"]["standard_push_share"]
        out += ["", f"{share:.0%} of these pushes stay within the no-step bound (below): a "
                f"robot that never steps survives about {share ** 2:.0%} of episodes with two "
                f"pushes and {share ** 3:.0%} with three.", "", *no_step_line(r["no_step"])]
    if "by_bound" in r:
        out += ["", "Falls before the next kick: " + bound_split(r["by_bound"]) + " (the "
                "kick's direction taken in the base's heading at the kick). By the kick's "
                "size as a share of the bound along its direction:", "",
                md_table(bound_bins(r["by_bound"]["bins"]))]
    if len(fell):
        out += ["", "Falls: " + ", ".join(
            f"{a:.1f} s ({b:.1f} s after a push)" if np.isfinite(b) else f"{a:.1f} s (no push)"
            for a, b in zip(fell["fell_s"], fell["since_push_s"], strict=True))]
    return out + [""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"stand": {"survival": r["survival"], "survival_ci95": list(r["survival_ci95"]),
                      "episodes": r["episodes"],
                      "seconds": r["seconds"], "pushes": r["pushes"],
                      "no_step_bound": r["no_step"], "falls_by_bound": r["by_bound"],
                      "table": json_records(r["table"]),
                      "push_table": json_records(r["push_table"])}}


def _stand_lines(stand: dict[str, Any]) -> list[str]:
    p, bound = stand["pushes"], stand.get("no_step_bound", {})
    if "push_interval_s" in p:  # summaries of the first stand protocol named them so
        p = {"interval_s": p["push_interval_s"], "max_per_axis_m_s": p["push_velocity_m_s"]}
    b = bound.get("bound_m_s", {})
    ci = stand.get("survival_ci95")  # summaries before the interval was recorded lack it
    ci_s = f" (95 % interval {pct(ci[0])} to {pct(ci[1])})" if ci else ""
    out = [f"- stand: {pct(stand['survival'])}{ci_s} of {stand['episodes']} episodes of "
           f"{stand['seconds']:g} s survived under random pushes (every {p['interval_s'][0]:g}-"
           f"{p['interval_s'][1]:g} s, up to {p['max_per_axis_m_s']:g} m/s per horizontal axis)"]
    if b:
        out[0] += (f"; no-step bound back / forward / sideways {b['back']:.2f} / "
                   f"{b['forward']:.2f} / {b['left']:.2f} m/s")
    if "falls_by_bound" in stand:
        out.append("- stand, falls after a kick: " + bound_split(stand["falls_by_bound"]))
    return out


PROTOCOL = Protocol("stand", lambda ctx, out, cfg, index: run_stand(
    ctx, out, cfg.stand_episodes, cfg.video), _stand_section, _summary, card=_stand_lines)
