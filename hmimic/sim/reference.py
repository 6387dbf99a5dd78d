"""Reference motions for reset (reference state initialisation) and for the motion critic.

Built from retargeted clips (arrays, as read by the stage layer): per frame a MuJoCo state
(qpos with the free joint, qvel with the base angular velocity in the base frame, as MuJoCo's
free joint wants) and the 78-d style feature, with the clip's label for label-weighted sampling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hmimic.sim.obs_terms import style_features
from hmimic.sim.spaces import projected_gravity, quat_rotate_inverse

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ClipArrays:
    """One retargeted clip (world frame, quaternions wxyz) at the control rate."""

    name: str
    label: str
    fps: float
    root_pos_m: Array  # (T, 3)
    root_quat_wxyz: Array  # (T, 4)
    root_lin_vel_world: Array  # (T, 3)
    root_ang_vel_world: Array  # (T, 3)
    q: Array  # (T, n)
    dq: Array  # (T, n)
    feet_pos_world_m: Array  # (T, 2, 3) left, right sole


def clip_arrays_from_frame(df, fps: float, name: str, label: str, source: str,
                           soles: tuple[str, str] = ("L_SOLE", "R_SOLE")) -> ClipArrays:
    """A retargeted clip's table (hmimic.io.clip_artifact columns) as arrays; `soles` are the
    robot spec's sole frames (left, right)."""
    from hmimic.errors import InputFileError
    from hmimic.io.clip_artifact import as_array, joint_columns

    names = joint_columns(df)

    def cols(prefix: str, axes: list[str]) -> Array:
        return df[[f"{prefix}_{a}" for a in axes]].to_numpy()

    feet = [f for f in soles if f"ee_{f}_x_m" in df.columns]
    if len(feet) != 2:
        raise InputFileError(source, f"clip has no ee_{soles[0]} / ee_{soles[1]} columns")
    feet_pos = np.stack([df[[f"ee_{f}_{a}_m" for a in "xyz"]].to_numpy() for f in feet], axis=1)
    return ClipArrays(name, label, fps, cols("root_pos", ["x_m", "y_m", "z_m"]),
                      cols("root_quat", list("wxyz")),
                      cols("root_lin_vel_world", ["x_m_s", "y_m_s", "z_m_s"]),
                      cols("root_ang_vel_world", ["x_rad_s", "y_rad_s", "z_rad_s"]),
                      as_array(df, "q_", "_rad", names), as_array(df, "dq_", "_rad_s", names),
                      feet_pos)


def clip_style_features(c: ClipArrays, names: tuple[str, ...] | None = None) -> Array:
    """(T, 16 + 2 n) style features of a reference clip (`names`: the style terms listed,
    env.style_features; None: the paper's)."""
    quat = c.root_quat_wxyz
    feet_rel = c.feet_pos_world_m - c.root_pos_m[:, None]
    feet_base = np.stack([quat_rotate_inverse(quat, feet_rel[:, i]) for i in range(2)], axis=1)
    return style_features(c.root_pos_m[:, 2], quat_rotate_inverse(quat, c.root_lin_vel_world),
                          quat_rotate_inverse(quat, c.root_ang_vel_world),
                          projected_gravity(quat), c.q, c.dq, feet_base, names)


def clip_mujoco_state(c: ClipArrays) -> tuple[Array, Array]:
    """qpos (T, 7 + n) and qvel (T, 6 + n) for MuJoCo's free joint conventions."""
    qpos = np.concatenate([c.root_pos_m, c.root_quat_wxyz, c.q], axis=1)
    ang_local = quat_rotate_inverse(c.root_quat_wxyz, c.root_ang_vel_world)
    qvel = np.concatenate([c.root_lin_vel_world, ang_local, c.dq], axis=1)
    return qpos, qvel


def planar_speed(c: ClipArrays, window_s: float = 0.5) -> Array:
    """(T,) horizontal root speed [m/s], a centred moving average over `window_s`."""
    v = np.linalg.norm(c.root_lin_vel_world[:, :2], axis=1)
    k = max(int(round(window_s * c.fps)), 1)
    pad = np.pad(v, (k // 2, k - 1 - k // 2), mode="edge")
    return np.convolve(pad, np.ones(k) / k, mode="valid")


@dataclass
class ReferenceMotions:
    """Reference clips, sampled by label. `sampling`:
    - "clip" (runs before issue 12): a label by its probability, a clip of it uniformly by
      count, a frame of it uniformly;
    - "frame": every frame has a label, its clip's, except that frames slower than
      `stand_speed_m_s` are "stand" (the standing parts of a start-walk-stop take); a label by
      its probability, then a frame of it uniformly over all its clips (so by duration)."""

    clips: list[ClipArrays]
    label_probabilities: dict[str, float]
    sampling: str = "clip"
    stand_speed_m_s: float = 0.25
    style_names: tuple[str, ...] | None = None  # env.style_features (None: the paper's)

    def __post_init__(self) -> None:
        self.features = [clip_style_features(c, self.style_names) for c in self.clips]
        self.states = [clip_mujoco_state(c) for c in self.clips]
        self.speeds = [planar_speed(c) for c in self.clips]
        self._index_labels()

    def extended(self, more: list[ClipArrays]) -> ReferenceMotions:
        """The same sampling over these clips plus `more`; only the new clips' features,
        states and speeds are computed."""
        out = object.__new__(ReferenceMotions)
        out.clips, out.label_probabilities = self.clips + more, self.label_probabilities
        out.sampling, out.stand_speed_m_s = self.sampling, self.stand_speed_m_s
        out.style_names = self.style_names
        out.features = self.features + [clip_style_features(c, self.style_names) for c in more]
        out.states = self.states + [clip_mujoco_state(c) for c in more]
        out.speeds = self.speeds + [planar_speed(c) for c in more]
        out._index_labels()
        return out

    def _index_labels(self) -> None:
        self.frame_labels = [self._frame_labels(k) for k in range(len(self.clips))]
        present = sorted({lbl for fl in self.frame_labels for lbl in fl})
        p = np.array([self.label_probabilities.get(lbl, 0.0) for lbl in present])
        if p.sum() <= 0:
            p = np.ones(len(present))
        self.labels = [lbl for lbl, pi in zip(present, p, strict=True) if pi > 0]
        self.label_p = p[p > 0] / p.sum()  # renormalised over the labels present and used
        self._by_label = [[k for k, c in enumerate(self.clips) if c.label == lbl]
                          for lbl in self.labels]
        self._frames: dict[tuple[int, int], tuple[NDArray[np.intp], NDArray[np.intp]]] = {}

    def _frame_labels(self, k: int) -> NDArray[np.str_]:
        c = self.clips[k]
        out = np.full(len(c.q), c.label, dtype=object)
        if self.sampling == "frame":
            out[self.speeds[k] < self.stand_speed_m_s] = "stand"
        return out

    def label_speed_range(self, label: str, lo_pct: float = 5.0, hi_pct: float = 95.0
                          ) -> tuple[float, float]:
        """Measured horizontal speeds of a label's frames (percentiles) [m/s]."""
        v = np.concatenate([sp[fl == label] for sp, fl in zip(self.speeds, self.frame_labels,
                                                              strict=True)])
        if label == "stand" or len(v) == 0:
            return 0.0, 0.0
        return float(np.percentile(v, lo_pct)), float(np.percentile(v, hi_pct))

    def _frames_of(self, li: int, margin: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """(clip ids, frames) of label `li` with at least `margin` frames to the clip end."""
        key = (li, margin)
        if key not in self._frames:
            ks, fs = [], []
            for k, fl in enumerate(self.frame_labels):
                f = np.flatnonzero(fl[:max(len(fl) - margin + 1, 1)] == self.labels[li])
                ks.append(np.full(len(f), k))
                fs.append(f)
            self._frames[key] = (np.concatenate(ks).astype(np.intp),
                                 np.concatenate(fs).astype(np.intp))
        return self._frames[key]

    def _pick(self, rng: np.random.Generator, n: int, margin: int,
              labels: NDArray[np.intp] | None = None) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """(clip ids, frames) of n draws: a label by its probability (or the given ones), then
        a frame of it as `sampling` says; vectorised per label."""
        lab = rng.choice(len(self.labels), size=n, p=self.label_p) if labels is None else labels
        clip_idx, frame = np.empty(n, dtype=np.intp), np.empty(n, dtype=np.intp)
        for li in np.unique(lab):
            at = np.flatnonzero(lab == li)
            if self.sampling == "frame":
                ks, fs = self._frames_of(int(li), margin)
                j = rng.integers(len(ks), size=len(at))
                clip_idx[at], frame[at] = ks[j], fs[j]
                continue
            cands = np.asarray(self._by_label[li], dtype=np.intp)
            k = cands[rng.integers(len(cands), size=len(at))]
            lengths = np.array([len(self.clips[c].q) for c in k])
            clip_idx[at], frame[at] = k, rng.integers(np.maximum(lengths - margin, 1))
        return clip_idx, frame

    def mean_joint_positions(self, n: int = 20000, seed: int = 0) -> Array:
        """(n_joints,) mean joint positions of frames drawn as the critic draws them."""
        ci, fr = self._pick(np.random.default_rng(seed), n, 1)
        return np.mean([self.clips[k].q[f] for k, f in zip(ci, fr, strict=True)], axis=0)

    def sample_states(self, rng: np.random.Generator, n: int,
                      labels: NDArray[np.intp] | None = None
                      ) -> tuple[Array, Array, NDArray[np.intp]]:
        """qpos (n, nq), qvel (n, nv) of random frames (label-weighted, or of the given label
        indices into `labels`), and their clip ids."""
        ci, fr = self._pick(rng, n, 1, labels)
        qpos = np.stack([self.states[k][0][f] for k, f in zip(ci, fr, strict=True)])
        qvel = np.stack([self.states[k][1][f] for k, f in zip(ci, fr, strict=True)])
        return qpos, qvel, ci

    def sample_transitions(self, rng: np.random.Generator, n: int, steps: int) -> Array:
        """(n, 78 (steps + 1)) stacks of consecutive style features, label-weighted."""
        return self.sample_labelled_transitions(rng, n, steps)[0]

    def sample_labelled_transitions(self, rng: np.random.Generator, n: int, steps: int
                                    ) -> tuple[Array, NDArray[np.intp]]:
        """sample_transitions and each one's label (an index into `labels`); the same draws."""
        lab = rng.choice(len(self.labels), size=n, p=self.label_p)
        ci, fr = self._pick(rng, n, steps + 1, lab)
        return np.stack([self.features[k][f:f + steps + 1].reshape(-1)
                         for k, f in zip(ci, fr, strict=True)]), lab


def initial_states(rng: np.random.Generator, n: int, stand_qpos: Array, nv: int,
                   reference: ReferenceMotions | None, reference_prob: float,
                   labels: NDArray[np.intp] | None = None) -> tuple[Array, Array]:
    """Reset states (qpos, qvel) for n environments: with probability `reference_prob` a
    reference frame (reference state initialisation, moved to the origin; of the given label
    indices when the commands drew them), else the stand pose at rest."""
    use_ref = (rng.random(n) < reference_prob if reference is not None
               else np.zeros(n, dtype=np.bool_))
    qpos = np.tile(stand_qpos, (n, 1))
    qvel = np.zeros((n, nv))
    if use_ref.any() and reference is not None:
        rq, rv, _ = reference.sample_states(rng, int(use_ref.sum()),
                                            None if labels is None else labels[use_ref])
        rq[:, :2] = 0.0  # start every episode at the origin
        qpos[use_ref], qvel[use_ref] = rq, rv
    return qpos, qvel
