"""`hmimic data feasibility`: what each retargeted clip asks of the robot's motors.

For every clip of a dataset index (labels filtered), the inverse dynamics of its retargeted
trajectory with the soles in contact carrying the base (hmimic.robot.inverse_dynamics): per
joint the 95th percentile of |torque| / effort limit and |speed| / velocity limit, the share of
frames beyond the DC motor envelope (hmimic.sim.actuators: the driving torque falls to zero at
the velocity limit), and per clip the base force no flat, non-sliding foot could supply (the
retargeted clips are kinematic: what they ask beyond the feet is not a motor's job)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hmimic.eval.gait import DEFAULT_RULE, kinematic_contact
from hmimic.eval.protocols import clip_speed
from hmimic.io.artifacts import make_meta, write_json
from hmimic.robot.inverse_dynamics import clip_inverse_dynamics, percentile_ratio
from hmimic.sim.config import SimConfig
from hmimic.sim.model import sole_geoms, stand_qpos
from hmimic.sim.support import GRAVITY_M_S2, sole_rectangles
from hmimic.skeleton.rotations import wxyz_to_xyzw
from hmimic.stages._files import save_table
from hmimic.stages._index import read_index
from hmimic.stages._sim import clip_arrays, index_robot, load_sim, sole_names


def _footprints(model: Any, robot: Any) -> np.ndarray:
    import mujoco

    left, right = (int(model.sensor_objid[mujoco.mj_name2id(
        model, mujoco.mjtObj.mjOBJ_SENSOR, f"{f}_sole_pos_world")]) for f in ("l", "r"))
    sites = (left, right)
    rect = sole_rectangles(model, stand_qpos(model, robot.stand_q()), sites, sole_geoms(model))
    return np.stack([np.stack([r.min(axis=0), r.max(axis=0)]) for r in rect])  # (2, 2, 2)


def beyond_envelope(tau: np.ndarray, qvel: np.ndarray, effort: np.ndarray,
                    v_max: np.ndarray) -> np.ndarray:
    """(T, n) where a torque exceeds what a DC motor with these limits delivers at that speed:
    along the motion e (1 - |w| / w0), against it e."""
    along = tau * np.sign(qvel) > 0
    avail = np.where(along, effort * (1.0 - np.abs(qvel) / v_max), effort)
    return np.abs(tau) > avail + 1e-9


def clip_feasibility(path: Path, label: str, rm, model, footprint: np.ndarray,
                     armature: np.ndarray, soles: tuple[str, str]) -> tuple[dict, list[dict]]:
    c = clip_arrays(path, label, soles)
    dt = 1.0 / c.fps
    speed = clip_speed(c)
    contact = kinematic_contact(c.feet_pos_world_m, dt, DEFAULT_RULE, speed_m_s=speed)
    q = np.concatenate([c.root_pos_m, wxyz_to_xyzw(c.root_quat_wxyz), c.q], axis=1)
    res = clip_inverse_dynamics(rm.model, q, dt, contact, soles, armature, footprint)
    weight = float(sum(rm.model.inertias[i].mass for i in range(rm.model.njoints))) * GRAVITY_M_S2
    tr = percentile_ratio(res.tau_nm, rm.effort_max)
    vr = percentile_ratio(res.qvel_rad_s, rm.v_max)
    beyond = beyond_envelope(res.tau_nm, res.qvel_rad_s, rm.effort_max, rm.v_max)
    joints = [{"clip": c.name, "label": label, "joint": j, "torque_p95_ratio": float(tr[k]),
               "speed_p95_ratio": float(vr[k]), "beyond_dc_envelope": float(beyond[:, k].mean())}
              for k, j in enumerate(rm.actuated_joints)]
    stance = contact.any(axis=1)
    worst_t, worst_v = int(np.argmax(tr)), int(np.argmax(vr))
    row = {"clip": c.name, "label": label, "speed_m_s": speed, "frames": len(q),
           "torque_p95_max_ratio": float(tr[worst_t]),
           "torque_worst_joint": rm.actuated_joints[worst_t],
           "speed_p95_max_ratio": float(vr[worst_v]),
           "speed_worst_joint": rm.actuated_joints[worst_v],
           "frames_beyond_dc_envelope": float(beyond.any(axis=1).mean()),
           "residual_force_rms_bw": float(np.sqrt((res.residual[:, :3] ** 2).sum(1).mean())
                                          / weight),
           "frames_residual_over_10pct_bw": float(
               (np.linalg.norm(res.residual[:, :3], axis=1) > 0.1 * weight).mean()),
           "flight_frames": float((~stance).mean())}
    return row, joints


def run_feasibility(index_path: Path, out: Path, labels: tuple[str, ...] = ("walk", "run"),
                    progress=None) -> dict[str, Any]:
    index = read_index(index_path)
    robot = index_robot(index_path)
    rm, model, _ = load_sim(robot, SimConfig())
    footprint, armature = _footprints(model, rm), model.dof_armature[6:].copy()
    soles = sole_names(rm.config)
    rows, joints = [], []
    entries = [e for e in index["clips"] if e["label"] in labels]
    for e in entries:
        row, per_joint = clip_feasibility(index_path.parent / e["clip"], e["label"], rm, model,
                                          footprint, armature, soles)
        rows.append(row)
        joints += per_joint
        if progress:
            progress(row)
    out.mkdir(parents=True, exist_ok=True)
    table, per_joint_df = pd.DataFrame(rows), pd.DataFrame(joints)
    save_table(table, out / "feasibility.parquet")
    save_table(per_joint_df, out / "feasibility_joints.parquet")
    summary = {"meta": make_meta({"labels": list(labels)}, {"index": index_path}),
               "clips": rows, "contact_rule": DEFAULT_RULE.as_dict()}
    write_json(out / "summary.json", summary)
    return summary
