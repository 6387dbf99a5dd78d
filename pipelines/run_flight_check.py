"""Are the run clips' flight phases ballistic, before and after retargeting? In the frames where
both feet are more than 5 cm above the floor (strict flight: no touchdown or take-off edges),
a body in flight falls at g: the pelvis's vertical acceleration there, in the source BVH (at its
own rate), in the retargeted clip's own flight, and in the retargeted clip over the source's
flight frames (issue 39, stop 44); and the retargeted clip's own contact labels (stop 45: from
the human's feet, hmimic.retarget.pipeline):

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


def source_flight(bvh: Path) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The BVH's strict-flight frames, hips height and rate (the lowest Left*/Right* foot, toe
    or ankle joints); None where the feet are named otherwise."""
    skel, motion, _ = skeleton_from_bvh(read_bvh(bvh))
    _, pos = forward_kinematics(skel.parents, motion.local_rot, motion.local_pos_m)
    feet = [[i for i, n in enumerate(skel.names) if re.match(side, n)
             and re.search(r"(?i)foot|toe|ankle", n)] for side in (r"Left|L_|l_", r"Right|R_|r_")]
    if not all(feet):
        return None
    fl = strict_flight(pos[:, feet[0], 2].min(axis=1), pos[:, feet[1], 2].min(axis=1))
    return (fl, pos[:, 0, 2], motion.fps) if fl.sum() >= 3 else None


def retargeted(index_path: Path, clip: str, src: tuple | None
               ) -> tuple[dict[str, float] | None, dict[str, float] | None]:
    """The retargeted clip in its own strict flight, and on the source's flight frames (by
    time, nearest frame)."""
    a = clip_arrays(index_path.parent / clip, "run")
    fl = strict_flight(a.feet_pos_world_m[:, 0, 2], a.feet_pos_world_m[:, 1, 2])
    own = pelvis_in_flight(a.root_pos_m[:, 2], fl, a.fps) if fl.sum() >= 3 else None
    if src is None:
        return own, None
    src_fl, _, src_fps = src
    k = np.clip(np.round(np.arange(len(a.q)) / a.fps * src_fps).astype(int), 0, len(src_fl) - 1)
    on_src = src_fl[k]
    on_src[:3] = on_src[-3:] = False
    return own, pelvis_in_flight(a.root_pos_m[:, 2], on_src, a.fps)


def labelled(clip_path: Path) -> str:
    """The retargeted clip's own contact labels: stance share per foot (mean of both),
    flight share (neither foot), and the pelvis's |vertical acceleration| 95th percentile (a
    foot lock the IK could not reach drops the pelvis for a frame or two)."""
    import pandas as pd

    df = pd.read_parquet(clip_path)
    c = df[["contact_left", "contact_right"]].to_numpy().astype(bool)
    t = df["time_s"].to_numpy()
    acc = np.gradient(np.gradient(df["root_pos_z_m"].to_numpy(), t), t)
    return (f"labels: stance {c.mean():.0%}, flight {(~c.any(axis=1)).mean():.0%}, "
            f"|a_z| p95 {np.percentile(np.abs(acc), 95):.0f} m/s^2")


def _text(r: dict[str, float] | None) -> str:
    return "-" if r is None else f"{r['flight']:.0%} flight, pelvis {r['acc_median']:+.1f} m/s^2"


def main(index_path: Path) -> None:
    mocap = resolve_data_dir() / "mocap"
    print("clip: source BVH | retargeted, own flight | retargeted, the source's flight frames "
          "(median vertical acceleration; g 9.8) | retargeted contact labels")
    for c in read_index(index_path)["clips"]:
        if c["label"] != "run":
            continue
        bvh = mocap / (Path(c["clip"]).stem + ".bvh")
        src = source_flight(bvh) if bvh.is_file() else None
        s = None if src is None else pelvis_in_flight(src[1], src[0], src[2])
        own, on_src = retargeted(index_path, c["clip"], src)
        print(f"{Path(c['clip']).stem}: {_text(s)} | {_text(own)} | {_text(on_src)} | "
              f"{labelled(index_path.parent / c['clip'])}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "data/processed/retarget/index.json"))
