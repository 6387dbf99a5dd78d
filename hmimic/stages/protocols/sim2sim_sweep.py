"""`sim2sim_sweep`: the sweep in the standalone deploy runner under nine setups (issue 39)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.stages._files import EXPORT_FILES, json_records, save_table
from hmimic.stages._policy import write_policy_files
from hmimic.stages.protocols.base import Protocol
from hmimic.stages.protocols.common import md_table

SWEEP_SETUPS = ("training", "friction 0.3", "friction 2.0", "mass -20%", "mass +20%",
                "motor -20%", "motor +20%", "latency 1 step", "soft contact (solref 0.05)")


def run_sim2sim_sweep(ctx: Any, out: Path, v_max: float | None, bin_m_s: float = 0.5
                      ) -> dict[str, Any]:
    """The exported policy in the standalone runner (hmimic.deploy) over the sweep 0 -> v_max
    (default 3.0 m/s) at 0.1 m/s^2 and 3 s held, under the training physics and each of eight
    changes (issue 39's sim-to-sim target): survival, the command reached at a fall, and the
    mean speed along the heading per command bin."""
    from hmimic.deploy import runner as D

    top = v_max if v_max is not None else 3.0
    exp = out / "export"
    write_policy_files(ctx.tp, exp / "policy")
    layout = D.load_layout(str(exp / "policy.json"))
    pol = D.OnnxPolicy(str(exp / "policy.onnx"))
    setups = [s for s in D.standard_setups() if s.name in SWEEP_SETUPS]
    rows = []
    for s in setups:
        r = D.run_sweep(pol, ctx.xml, layout, s, top, seed=ctx.seed)
        row: dict[str, Any] = {"setup": s.name, "survived": r["survived"],
                               "command_at_fall_m_s": r["command_at_fall_m_s"]}
        cmd, v = r["command_m_s"], r["speed_heading_m_s"]
        valid = np.arange(len(cmd)) < (r["fell_at_step"] if r["fell_at_step"] >= 0 else len(cmd))
        for lo in np.arange(0.0, top - 1e-9, bin_m_s):
            sel = valid & (cmd >= lo) & (cmd < lo + bin_m_s)
            row[f"speed_{lo:.1f}-{lo + bin_m_s:.1f}"] = float(v[sel].mean()) if sel.any() \
                else float("nan")
        rows.append(row)
    table = pd.DataFrame(rows)
    changed = table[table["setup"] != "training"]
    return {"table": table, "v_max": top, "survived_changed": int(changed["survived"].sum()),
            "changed": len(changed),
            "files": [save_table(table, out / "sim2sim_sweep.parquet"), *EXPORT_FILES]}


def sim2sim_sweep_section(r: dict[str, Any], md_table: Any) -> list[str]:
    return ["## Sim-to-sim over the sweep (`sim2sim_sweep`, issue 39)", "",
            f"The exported ONNX policy in the standalone runner (`hmimic deploy`), forward "
            f"command 0 -> {r['v_max']:g} m/s at 0.1 m/s^2 after 2 s standing, then 3 s held; "
            f"one episode per setup. Survived in {r['survived_changed']} of the "
            f"{r['changed']} changed setups. Speed along the heading per command bin [m/s]:", "",
            md_table(r["table"]), ""]


def _summary(r: dict[str, Any]) -> dict[str, Any]:
    return {"sim2sim_sweep": {"table": json_records(r["table"]), "v_max": r["v_max"],
                              "survived_changed": r["survived_changed"],
                              "changed": r["changed"]}}


PROTOCOL = Protocol("sim2sim_sweep", lambda ctx, out, cfg, index: run_sim2sim_sweep(
    ctx, out, cfg.v_max), lambda r: sim2sim_sweep_section(r, md_table), _summary)
