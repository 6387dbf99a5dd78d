"""The DC motor law (hmimic.sim.actuators): MuJoCo's dcmotor actuator against the torque-speed
envelope written out by hand, the numpy twin against MuJoCo's own force, the gains readable and
writable whichever the law, and JAXON standing on it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hmimic.sim.actuators import (
    add_actuator,
    delivered_torque,
    no_load_speed,
    pd_gains,
    saturation,
    set_pd_gains,
    torque_envelope,
)
from hmimic.sim.config import SimConfig
from hmimic.stages._robot import resolve_robot

PENDULUM = """<mujoco><option timestep="0.005" integrator="implicitfast"/><worldbody><body>
<joint name="j" type="hinge" axis="0 1 0" armature="1" range="-3 3" actuatorfrcrange="-492 492"
 actuatorfrclimited="true"/>
<geom type="capsule" size=".05" fromto="0 0 0 0 0 -1" mass="5"/></body></worldbody></mujoco>"""


def _one_joint(law: str, kp: float = 5000.0, kd: float = 50.0, w0: float = 17.0):
    spec = mujoco.MjSpec.from_string(PENDULUM)
    add_actuator(spec, spec.joint("j"), kp, kd, law, w0)
    return spec.compile()


def _by_hand(u: float, q: float, qd: float, kp=5000.0, kd=50.0, e=492.0, w0=17.0) -> float:
    """The envelope from its definition: driving along the motion the torque may not exceed
    e (1 - |qd| / w0) (negative past w0: back-EMF brakes), braking it may not exceed e."""
    tau = float(np.clip(kp * (u - q) - kd * qd, -e, e))  # the current limit
    s = 1.0 if qd >= 0 else -1.0
    along = max(e * (1.0 - abs(qd) / w0), -e)  # most torque along the motion
    return s * min(s * tau, along)


@pytest.mark.parametrize("u,q,qd", [(0.01, 0, 0), (0.5, 0, 0), (0.5, 0, 10), (-0.5, 0, 10),
                                    (1.0, 0, 16), (1.0, 0, -16), (1.0, 0, 20), (-1.0, 0, -20),
                                    (0.0, 0.2, 8.5), (0.3, 0.1, -3.0)])
def test_dcmotor_force_is_the_envelope_by_hand(u: float, q: float, qd: float) -> None:
    m = _one_joint("dcmotor")
    d = mujoco.MjData(m)
    d.qpos[0], d.qvel[0], d.ctrl[0] = q, qd, u
    mujoco.mj_forward(m, d)
    assert d.actuator_force[0] == pytest.approx(_by_hand(u, q, qd), abs=1e-6)
    twin = delivered_torque(m, np.array([u]), np.array([q]), np.array([qd]))
    assert twin[0] == pytest.approx(d.actuator_force[0], abs=1e-6)


def test_position_law_unchanged_and_envelope_flat() -> None:
    m = _one_joint("position")
    assert no_load_speed(m)[0] == np.inf
    lo, hi = torque_envelope(m, np.array([30.0]))
    assert (lo[0], hi[0]) == (-492.0, 492.0)
    d = mujoco.MjData(m)
    d.qvel[0], d.ctrl[0] = 16.0, 1.0
    mujoco.mj_forward(m, d)
    assert d.actuator_force[0] == pytest.approx(492.0)  # no torque-speed limit


def test_gains_read_and_written_whichever_the_law() -> None:
    for law in ("position", "dcmotor"):
        m = _one_joint(law, kp=1234.0, kd=5.5)
        kp, kd = pd_gains(m)
        assert (kp[0], kd[0]) == (1234.0, 5.5)
        set_pd_gains(m, np.array([100.0]), np.array([2.0]))
        d = mujoco.MjData(m)
        d.qpos[0], d.qvel[0], d.ctrl[0] = 0.0, 1.0, 0.1
        mujoco.mj_forward(m, d)
        assert d.actuator_force[0] == pytest.approx(100.0 * 0.1 - 2.0 * 1.0)
    assert no_load_speed(m)[0] == pytest.approx(17.0)


def test_saturation_flags_the_envelope() -> None:
    m = _one_joint("dcmotor")
    qd = np.array([8.5])  # half the no-load speed: 246 N m left along the motion
    assert saturation(m, np.array([246.0]), qd)[0]
    assert not saturation(m, np.array([200.0]), qd)[0]
    assert saturation(m, np.array([-492.0]), qd)[0]


def test_unknown_law_and_missing_limit_are_errors() -> None:
    spec = mujoco.MjSpec.from_string(PENDULUM)
    with pytest.raises(ValueError, match="unknown law"):
        add_actuator(spec, spec.joint("j"), 1.0, 0.0, "hydraulic")
    with pytest.raises(ValueError, match="velocity limit"):
        add_actuator(spec, spec.joint("j"), 1.0, 0.0, "dcmotor", None)


def test_jaxon_on_dc_motors_stands_and_matches_position_servo(urdf) -> None:
    """The whole robot on the DC motor law: the URDF's velocity limits become the no-load
    speeds, it holds the stand pose for 2 s as the position servo does (far below the
    envelope's knee), and MuJoCo's force equals the numpy twin at every step."""
    from hmimic.sim.model import stand_qpos
    from hmimic.stages._sim import load_sim

    robot, m_dc, xml = load_sim(resolve_robot(urdf), SimConfig(actuator="dcmotor"))
    _, m_pos, _ = load_sim(resolve_robot(urdf), SimConfig())
    w0 = no_load_speed(m_dc)
    names = [m_dc.actuator(i).name for i in range(m_dc.nu)]
    assert w0[names.index("LLEG_JOINT3")] == pytest.approx(17.0)
    assert w0[names.index("LARM_JOINT1")] == pytest.approx(4.0)
    assert 'gaintype="dcmotor"' in xml
    out = []
    for m in (m_dc, m_pos):
        d = mujoco.MjData(m)
        d.qpos[:] = stand_qpos(m, robot.stand_q())
        d.ctrl[:] = robot.stand_q()
        for _ in range(400):
            mujoco.mj_step(m, d)
            if m is m_dc:
                twin = delivered_torque(m, d.ctrl, d.qpos[7:], d.qvel[6:])
                mujoco.mj_forward(m, d)
                np.testing.assert_allclose(d.actuator_force, twin, atol=1e-6)
        out.append(d.qpos.copy())
    assert out[0][2] > 0.8  # standing
    np.testing.assert_allclose(out[0], out[1], atol=2e-3)
