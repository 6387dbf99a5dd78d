"""Are the retargeted run clips' flight phases ballistic? In the frames where neither sole
touches (the gait metrics' kinematic contact rule, its speed threshold grown with the clip's
speed), the whole-body CoM of a real flight falls
at g; its vertical acceleration is computed here with pinocchio from the retargeted joint and
root trajectories (issue 39, stop 44):

    HMIMIC_DATA=../shared/data .venv/bin/python pipelines/run_flight_check.py [INDEX]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

from hmimic.eval.gait import DEFAULT_RULE, kinematic_contact
from hmimic.sim.reference import ClipArrays
from hmimic.stages._index import read_index
from hmimic.stages._robot import load_model
from hmimic.stages._sim import clip_arrays, index_robot


def com_height_m(model: pin.Model, a: ClipArrays) -> np.ndarray:
    data = model.createData()
    out = []
    for p, quat, q in zip(a.root_pos_m, a.root_quat_wxyz, a.q, strict=True):
        x = np.concatenate([p, [quat[1], quat[2], quat[3], quat[0]], q])  # pinocchio: xyzw
        out.append(pin.centerOfMass(model, data, x)[2])
    return np.array(out)


def flight_check(model: pin.Model, a: ClipArrays) -> dict[str, float]:
    dt = 1.0 / a.fps
    acc = np.gradient(np.gradient(com_height_m(model, a), dt), dt)
    speed = float(np.linalg.norm(a.root_pos_m[-1, :2] - a.root_pos_m[0, :2])) / (len(a.q) * dt)
    contact = kinematic_contact(a.feet_pos_world_m, dt, DEFAULT_RULE, speed_m_s=speed)
    flight = ~contact.any(axis=1)
    flight[:2] = flight[-2:] = False  # the differences' ends
    if flight.sum() < 3:
        return {"flight": float(flight.mean())}
    return {"flight": float(flight.mean()), "com_acc_z_mean": float(acc[flight].mean()),
            "com_acc_z_median": float(np.median(acc[flight])),
            "sole_height_min_m": float(a.feet_pos_world_m[flight][:, :, 2].min())}


def main(index_path: Path) -> None:
    index = read_index(index_path)
    model = load_model(index_robot(index_path)).model
    for c in index["clips"]:
        if c["label"] != "run":
            continue
        a = clip_arrays(index_path.parent / c["clip"], "run")
        r = flight_check(model, a)
        if "com_acc_z_mean" not in r:
            print(f"{a.name}: too few flight frames")
            continue
        print(f"{a.name}: {r['flight']:.0%} flight; CoM z'' in flight "
              f"{r['com_acc_z_mean']:+.1f} m/s^2 (median {r['com_acc_z_median']:+.1f}; "
              f"ballistic -9.8); lowest sole in flight {r['sole_height_min_m']:.3f} m")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "data/processed/retarget/index.json"))
