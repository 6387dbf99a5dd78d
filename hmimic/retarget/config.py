"""Typed, validated configuration of the retarget stage (stored resolved in every output)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

#: Named weight presets (kappa_1, kappa_2, kappa_3). "paper" is HumanMimic's (1, 1, 0.2) on raw
#: costs (m^2 against rad^2), where the displacement term dominates; "metric" weights positions
#: 100x so that millimetre errors cost as much as 0.02 rad of displacement.
WEIGHT_PRESETS: dict[str, tuple[float, float, float]] = {
    "paper": (1.0, 1.0, 0.2),
    "metric": (100.0, 100.0, 0.2),
}


class QualityThresholds(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")
    key_joint_err_mean_m: float = 0.03
    foot_skate_mean_m_s: float = 0.05
    penetration_max_m: float = 0.005
    solver_failure_fraction: float = 0.05


class RetargetConfig(BaseModel):
    """Every field of the retarget stage; `hmimic retarget --set key=value` overrides them."""

    model_config = ConfigDict(frozen=True, extra="forbid")
    fps: float = Field(50.0, gt=0, description="output (control) rate [Hz]")
    weights: Literal["paper", "metric"] = "metric"
    # "aligned": bone vectors rotated so the source rest pose maps onto the robot's rest pose
    # (s_k R_c A_k R_c^T r'_k); "paper": the paper's plain scaling r_k = s_k r'_k.
    bone_mode: Literal["aligned", "paper"] = "aligned"
    rot_weight_m_per_rad: float = Field(1.0, ge=0, description="pose goal: metres per radian")
    solver: Literal["gn", "ipopt"] = "gn"
    # Root pose: "carry" keeps the paper's root (scaled position, carried-over orientation);
    # "refine" lets the IK correct it within bounds, regularised towards the carried-over pose.
    root: Literal["carry", "refine"] = "carry"
    root_rot_weight_per_rad: float = Field(1.0, ge=0)
    root_pos_weight_per_m: float = Field(10.0, ge=0)
    root_rot_max_rad: float = Field(0.35, gt=0)
    root_pos_max_m: float = Field(0.10, gt=0)
    root_rot_rate_rad_s: float = Field(3.0, gt=0)
    root_pos_rate_m_s: float = Field(1.0, gt=0)
    max_iter: int = Field(8, ge=1, description="Gauss-Newton iterations per frame")
    max_iter_hard: int = Field(60, ge=1, description="more iterations for unconverged frames")
    rel_tol: float = Field(1e-4, gt=0, description="converged: relative cost decrease below")
    jit: bool = True
    vel_limit_scale: float = Field(1.0, gt=0, description="scales the URDF velocity limits")
    smoothing: Literal["zero_lag", "ema", "none"] = "zero_lag"
    smoothing_alpha: float = Field(0.6, gt=0, le=1)
    drop_tpose: Literal["auto", "yes", "no"] = "auto"
    foot_lock: bool = True
    contact_sole_weight: float = Field(3.0, ge=0, description="sole goal weight in contact")
    contact_height_m: float = Field(0.04, gt=0, description="sole above floor still in contact")
    contact_speed_m_s: float = Field(0.35, gt=0, description="sole slower than this: contact")
    # whose feet the contact labels come from: "source", the human's own ankle and toe joints
    # (their flight phases are ballistic: the hips fall at g, pipelines/run_flight_check.py);
    # "targets", the scaled robot sole goals (until stop 45: the scaling lifted the runs'
    # soles off the floor in a third of each stance, shortening every stance)
    contact_from: Literal["source", "targets"] = "source"
    contact_speed_fraction: float = Field(0.35, ge=0, description="source rule: speed "
                                          "threshold grows to this x the clip's root speed")
    ground_reach_tol_m: float | None = Field(0.02, gt=0, description="ground offset: leave "
                                             "out contact frames the IK could not reach")
    lock_ramp_frames: int = Field(3, ge=0, description="foot-lock correction fades in/out")
    feet: tuple[str, str] = ("l_ankle", "r_ankle")  # end-effector names of the soles
    thresholds: QualityThresholds = QualityThresholds()
    filmstrip: bool = True  # PNG of source beside robot for a few frames, next to the clip

    @property
    def kappa(self) -> tuple[float, float, float]:
        return WEIGHT_PRESETS[self.weights]
