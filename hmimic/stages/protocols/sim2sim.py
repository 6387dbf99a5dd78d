"""`sim2sim`: the exported policy in the standalone deploy runner under changed physics."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.stages._files import EXPORT_FILES, json_records, save_table
from hmimic.stages._policy import write_policy_files
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table
from hmimic.stages.protocols.context import Context


def run_sim2sim(ctx: Context, out: Path, seconds: float = 10.0) -> dict[str, Any]:
    from hmimic.deploy import runner as D

    exp = out / "export"
    write_policy_files(ctx.tp, exp / "policy")
    layout = D.load_layout(str(exp / "policy.json"))
    pol = D.OnnxPolicy(str(exp / "policy.onnx"))
    commands = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]])
    rows = []
    for s in D.standard_setups():
        r = D.run_episodes(pol, ctx.xml, layout, s, commands, seconds, ctx.seed)
        rows.append({"setup": s.name, "survival": r["survival"],
                     "tracking_error_m_s": r["tracking_error_m_s"],
                     "speed_at_0_0.5_1.0_m_s": " / ".join(f"{v:.2f}" for v in r["speed_x_m_s"]),
                     "timestep_ms": r["timestep_s"] * 1000, "substeps": r["substeps"]})
    table = pd.DataFrame(rows)
    return {"table": table, "randomization": ctx.cfg.env.randomization.model_dump(mode="json"),
            "fall_height_m": float(layout.get("termination", {}).get("min_base_height_m", 0.5)),
            "files": [save_table(table, out / "sim2sim.parquet"), *EXPORT_FILES]}


def _sim2sim_section(r: dict[str, Any]) -> list[str]:
    return ["## Sim-to-sim (`sim2sim`)", "",
            "`hmimic deploy`'s standalone runner (ONNX + policy.json + the MJCF; nothing "
            "from the training env), 10 s episodes at 0, 0.5 and 1.0 m/s, one change "
            "from the training physics per row; a fall is the base below "
            f"{r.get('fall_height_m', 0.5):g} m (the robot's).", "",
            md_table(r["table"]), "",
            f"Training randomisation (for comparison): `{json.dumps(r['randomization'])}`", ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"sim2sim": {"table": json_records(r["table"]),
                        "training_randomization": r["randomization"]}}


def _sim2sim_lines(s2s: dict[str, Any]) -> list[str]:
    rows = s2s.get("table", [])
    ok = [r for r in rows if r["survival"] >= 1.0 and r["tracking_error_m_s"] <= 0.2]
    return [f"- sim2sim: {len(ok)} of {len(rows)} setups pass (survival 1.0, tracking error "
            "<= 0.2 m/s); failing: " + (", ".join(r["setup"] for r in rows if r not in ok)
                                         or "none")] if rows else []


PROTOCOL = Protocol("sim2sim", lambda ctx, out, cfg, index: run_sim2sim(ctx, out),
                    _sim2sim_section, _summary, card=_sim2sim_lines)
