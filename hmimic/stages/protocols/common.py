"""What several protocols share: Markdown tables, the video of a recording, the stand pose's
no-step push bound and the falls against it, the push magnitudes and stair heights."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.errors import HmimicError
from hmimic.eval import protocols as P
from hmimic.stages._sim import write_video

PUSH_MAGNITUDES = np.round(np.arange(0.2, 1.01, 0.1), 2)


STAIR_HEIGHTS_M = (0.025, 0.05, 0.075, 0.1)


def md_table(df: pd.DataFrame, cols: list[str] | None = None, digits: int = 3) -> str:
    cols = [c for c in (cols or list(df.columns)) if c in df.columns]

    def fmt(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return "nan" if not np.isfinite(v) else f"{v:.{digits}g}"
        return str(v)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for _, r in df.iterrows()]
    return "\n".join(lines)


def bound_split(fb: dict[str, Any]) -> str:
    """'k of n (x %) within the no-step bound, k of n (y %) beyond it' (falls_by_bound)."""
    def side(d: dict[str, float]) -> str:
        rate = f"{d['fall_rate']:.0%}" if d["pushes"] else "-"
        return f"{d['falls']} of {d['pushes']} kicks ({rate})"
    out = f"{side(fb['within'])} within the no-step bound, {side(fb['beyond'])} beyond it"
    if "stepped" in fb["beyond"]:
        b = fb["beyond"]
        out += f"; {b['stepped']} of the kicks beyond it answered by a step"
    return out


def bound_bins(bins: list[dict[str, Any]]) -> pd.DataFrame:
    """falls_by_bound's bins as a table: kick / bound range, kicks, falls, fall rate, and
    (where counted) the kicks answered by a step and the falls among them."""
    rows = []
    for b in bins:
        row = {"kick / no-step bound": (f"{b['share_from']:g}-{b['share_to']:g}"
                                        if b["share_to"] is not None
                                        else f"> {b['share_from']:g}"),
               "kicks": b["pushes"], "falls": b["falls"],
               "fall rate": "-" if b["fall_rate"] is None else f"{b['fall_rate']:.0%}"}
        if "stepped" in b:
            row |= {"stepped": b["stepped"], "falls after a step": b["stepped_falls"]}
        rows.append(row)
    return pd.DataFrame(rows)


def no_step_line(ns: dict[str, Any]) -> list[str]:
    """The LIP bound (hmimic.eval.capture) beside a standing push table."""
    cells = ", ".join(f"{d} {v:.2f}" for d, v in ns["bound_m_s"].items())
    return [f"Without a step (the linear inverted pendulum's capture point inside the stand "
            f"pose's support polygon, CoM {ns['com_height_m']:.2f} m high) a push is "
            f"recoverable up to [m/s]: {cells}; a hip strategy stretches this a little, past "
            f"it the robot must step.", ""]


def no_step_bound(ctx: Any) -> dict[str, Any]:
    """The LIP bound on pushes taken standing without a step (hmimic.eval.capture), in the
    stand pose (facing +x): per push-matrix direction, and the share of standard pushes."""
    from hmimic.eval.capture import fraction_within, no_step_push_bound

    com, pts = ctx.support
    ang = np.arange(len(P.DIRECTIONS)) * np.pi / 4
    bound = no_step_push_bound(com, pts, ang)
    return {"com_height_m": float(com[2]),
            "bound_m_s": dict(zip(P.DIRECTIONS, bound.round(3).tolist(), strict=True)),
            "standard_push_share": fraction_within(
                com, pts, P.STANDARD_PUSHES["push_velocity_m_s"])}


def push_falls_by_bound(ctx: Any, pushes: pd.DataFrame) -> dict[str, Any]:
    """The stand protocol's kicks against the stand pose's no-step bound along their
    direction (adds the `no_step_bound_m_s` column; falls_by_bound)."""
    from hmimic.eval.capture import falls_by_bound, no_step_push_bound

    com, pts = ctx.support
    pushes["no_step_bound_m_s"] = no_step_push_bound(com, pts, pushes["direction_rad"].to_numpy())
    return falls_by_bound((pushes["dv_m_s"] / pushes["no_step_bound_m_s"]).to_numpy(),
                          pushes["fell_after"].to_numpy(),
                          stepped_after=(pushes["steps_after"] > 0).to_numpy())


def record_video(ctx: Any, rec: Any, path: Path, env_i: int = 0) -> str:
    from hmimic.eval.gait import heading_speed
    from hmimic.viz.video import render_frames

    w = rec.env(env_i)
    qpos = np.concatenate([w["base_pos_m"], w["base_quat_wxyz"], w["q"]], axis=1)
    along, _ = heading_speed(w["base_pos_m"], w["base_quat_wxyz"], rec.dt_s)
    try:
        frames = render_frames(ctx.model, qpos, w["command"][:, 0], along)
    except Exception as e:  # noqa: BLE001 (no GL context)
        raise HmimicError(f"rendering unavailable ({e}); set MUJOCO_GL=egl") from None
    write_video(path, frames, int(round(0.5 / rec.dt_s)))
    return path.name


def pct(x: float | None) -> str:
    """A share as a whole percentage ("-" for none)."""
    return "-" if x is None else f"{100 * x:.0f} %"
