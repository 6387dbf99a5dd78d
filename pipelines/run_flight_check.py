"""Are the run clips' flight phases ballistic, before and after retargeting? In the frames where
both feet are more than 5 cm above the floor (strict flight: no touchdown or take-off edges),
a body in flight falls at g: the pelvis's vertical acceleration there, in the source BVH (at its
own rate) and in the retargeted clip (issue 39, stop 44):

    HMIMIC_DATA=../shared/data .venv/bin/python pipelines/run_flight_check.py [INDEX]
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

from hmimic.io.bvh import read_bvh
from hmimic.io.datadir import resolve_data_dir
from hmimic.skeleton.tree import forward_kinematics, skeleton_from_bvh
from hmimic.stages._index import read_index
from hmimic.stages._sim import clip_arrays

CLEAR_M = 0.05  # both feet this far above the floor: strict flight


def strict_flight(left_z: np.ndarray, right_z: np.ndarray) -> np.ndarray:
    floor = min(np.percentile(left_z, 5), np.percentile(right_z, 5))
    out = (left_z > floor + CLEAR_M) & (right_z > floor + CLEAR_M)
    out[:3] = out[-3:] = False  # the differences' ends
    return out


def pelvis_in_flight(pelvis_z: np.ndarray, flight: np.ndarray, fps: float) -> dict[str, float]:
    acc = np.gradient(np.gradient(pelvis_z, 1.0 / fps), 1.0 / fps)
    return {"flight": float(flight.mean()), "acc_median": float(np.median(acc[flight])),
            "frames": int(flight.sum())}


def source(bvh: Path) -> dict[str, float] | None:
    """The BVH's hips and lowest foot joints (Left*/Right* foot, toe or ankle joints)."""
    skel, motion, _ = skeleton_from_bvh(read_bvh(bvh))
    _, pos = forward_kinematics(skel.parents, motion.local_rot, motion.local_pos_m)
    feet = [[i for i, n in enumerate(skel.names) if re.match(side, n)
             and re.search(r"(?i)foot|toe|ankle", n)] for side in (r"Left|L_|l_", r"Right|R_|r_")]
    if not all(feet):
        return None
    fl = strict_flight(pos[:, feet[0], 2].min(axis=1), pos[:, feet[1], 2].min(axis=1))
    return pelvis_in_flight(pos[:, 0, 2], fl, motion.fps) if fl.sum() >= 3 else None


def retargeted(index_path: Path, clip: str) -> dict[str, float] | None:
    a = clip_arrays(index_path.parent / clip, "run")
    fl = strict_flight(a.feet_pos_world_m[:, 0, 2], a.feet_pos_world_m[:, 1, 2])
    return pelvis_in_flight(a.root_pos_m[:, 2], fl, a.fps) if fl.sum() >= 3 else None


def _text(r: dict[str, float] | None) -> str:
    return "-" if r is None else f"{r['flight']:.0%} flight, pelvis {r['acc_median']:+.1f} m/s^2"


def main(index_path: Path) -> None:
    mocap = resolve_data_dir() / "mocap"
    print("clip: source BVH | retargeted (median vertical acceleration in strict flight; g 9.8)")
    for c in read_index(index_path)["clips"]:
        if c["label"] != "run":
            continue
        bvh = mocap / (Path(c["clip"]).stem + ".bvh")
        src = source(bvh) if bvh.is_file() else None
        print(f"{Path(c['clip']).stem}: {_text(src)} | {_text(retargeted(index_path, c['clip']))}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "data/processed/retarget/index.json"))
