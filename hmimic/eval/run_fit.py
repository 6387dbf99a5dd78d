"""The running reference as a fit against speed (issue 39).

The run clips are short (0.4-1.6 s, one to two strides each), so no single clip is a reference
for a speed: step frequency and stride are fitted as lines against the clips' measured speeds,
value = a + b v, with the residuals' standard deviation as the spread. A clip without one
alternating step (too short) is left out of the fit and named."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class LineFit:
    intercept: float
    slope: float  # per m/s
    residual_std: float
    n: int

    def at(self, speed_m_s: float) -> float:
        return self.intercept + self.slope * speed_m_s


def fit_line(speeds_m_s: list[float], values: list[float]) -> LineFit:
    """Least-squares line through (speed, value) points (finite ones); residual std with
    n - 2 degrees of freedom (0 with two points or fewer)."""
    v, y = np.asarray(speeds_m_s, float), np.asarray(values, float)
    ok = np.isfinite(v) & np.isfinite(y)
    v, y = v[ok], y[ok]
    if len(v) < 2:
        raise ValueError(f"a line needs two points with finite values, got {len(v)}")
    slope, icpt = np.polyfit(v, y, 1)
    res = y - (icpt + slope * v)
    std = float(np.sqrt((res ** 2).sum() / (len(v) - 2))) if len(v) > 2 else 0.0
    return LineFit(float(icpt), float(slope), std, int(len(v)))


def run_reference_fit(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Rows: a clip's name, measured speed `command_m_s`, `step_freq_hz` and `stride_m` (the
    gait protocol's reference metrics). Returns both fits, the clips used and left out, and
    each clip's cadence check (stride x frequency against its speed)."""
    used = [r for r in rows if np.isfinite(r["step_freq_hz"]) and np.isfinite(r["stride_m"])]
    speeds = [float(r["command_m_s"]) for r in used]
    freq = fit_line(speeds, [float(r["step_freq_hz"]) for r in used])
    stride = fit_line(speeds, [float(r["stride_m"]) for r in used])
    return {"step_freq_hz": asdict(freq), "stride_m": asdict(stride),
            "clips": [r["clip"] for r in used],
            "left_out": [r["clip"] for r in rows if r not in used],
            "cadence_check": [{"clip": r["clip"], "speed_m_s": float(r["command_m_s"]),
                               "stride_x_freq_m_s": float(r["stride_m"] * r["step_freq_hz"])}
                              for r in used]}


def fit_from_dict(d: dict[str, Any]) -> LineFit:
    return LineFit(**d)
