"""MuJoCo model of the robot, built from its URDF with MjSpec (an MJCF robot's own model is
adapted in hmimic.sim.model_mjcf, with the same floor, sites, sensors and actuators).

- free-floating base (the URDF's root link gets a free joint), a floor plane;
- the config's locked joints (head, fingers, lidar) become fixed; the 31 others keep the URDF's
  limits and damping, plus armature gear_ratio^2 x rotor_inertia read from the VRML main model
  (the URDF has none; without it explicit PD at 5 ms goes unstable);
- collision geometry: primitives fitted to the per-link convex hulls: a box for each sole (the
  hull's bounding box), a capsule along the principal axis for every other link; contacts only
  between the robot and the floor (no self-collision);
- one position actuator per actuated joint: tau = kp (q* - q) - kd qdot, clipped at the URDF
  effort (forcerange), target within the joint range; with `sim.actuator: dcmotor` also within
  a DC motor's torque-speed envelope reaching zero at the URDF velocity limit
  (hmimic.sim.actuators).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from numpy.typing import NDArray

from hmimic.robot.spec import ActuatorGroup, RobotSpec
from hmimic.robot.vrml import VrmlModel
from hmimic.sim.actuators import add_actuator
from hmimic.sim.config import PdGain, SimConfig
from hmimic.skeleton.rotations import matrix_to_quat_wxyz, rpy_to_matrix

Array = NDArray[np.float64]

ROBOT_CONTYPE, FLOOR_CONTYPE = 2, 1  # robot-floor contacts only
TERRAIN_BODY = "terrain"  # static body holding the floor plane and all terrain geoms


def _urdf_for_mujoco(urdf_xml: str, config: RobotSpec) -> str:
    root = ET.fromstring(urdf_xml)
    for j in root.findall("joint"):
        if j.get("name") in config.locked_joints:
            j.set("type", "fixed")
    ET.SubElement(ET.SubElement(root, "mujoco"), "compiler",
                  {"fusestatic": "false", "discardvisual": "true", "balanceinertia": "true"})
    return ET.tostring(root, encoding="unicode")


def fit_capsule(v: Array) -> tuple[Array, Array, float]:
    """Capsule (end points a, b and radius) along the principal axis of hull vertices."""
    c = v.mean(axis=0)
    _, _, vt = np.linalg.svd(v - c, full_matrices=False)
    axis = vt[0]
    t = (v - c) @ axis
    perp = np.linalg.norm((v - c) - np.outer(t, axis), axis=1)
    r = float(np.percentile(perp, 75))
    lo, hi = t.min() + r, t.max() - r
    if hi < lo:
        lo = hi = 0.5 * (t.min() + t.max())
    return c + lo * axis, c + hi * axis, max(r, 0.01)


Hulls = dict[str, Array]  # link name -> convex-hull vertices (N, 3) [m] in the link frame


def _add_geoms(spec: mujoco.MjSpec, config: RobotSpec, hulls: Hulls,
               sole_links: set[str], friction: float) -> None:
    for body in spec.bodies[1:]:
        if body.name not in hulls:
            continue
        v = hulls[body.name]
        g = body.add_geom()
        g.name = f"{body.name}_col"
        g.contype, g.conaffinity = ROBOT_CONTYPE, FLOOR_CONTYPE
        g.friction = [friction, 0.005, 0.0001]
        g.rgba = [0.7, 0.7, 0.75, 1.0]
        if body.name in sole_links:
            lo, hi = v.min(axis=0), v.max(axis=0)
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = list((hi - lo) / 2)
            g.pos = list((hi + lo) / 2)
        else:
            a, b, r = fit_capsule(v)
            g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
            g.fromto = list(a) + list(b)
            g.size = [r, 0, 0]
        g.mass = 0.0  # collision only: masses and inertias stay the URDF's
        g.density = 0.0


def build_spec(urdf_xml: str, config: RobotSpec, sim: SimConfig, vrml: VrmlModel | None,
               hulls: Hulls) -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(urdf_xml, config))
    spec.modelname = config.name
    base = spec.body(config.base_link)
    base.add_freejoint().name = "root"
    _options(spec, sim)
    add_floor(spec, sim)
    feet = _feet(config)
    soles = {feet.left.link, feet.right.link}
    _add_geoms(spec, config, hulls, soles, sim.floor_friction)
    _joints_and_actuators(spec, config, sim, vrml, urdf_velocity_limits(urdf_xml))
    add_sites(spec, config)
    return spec


def add_floor(spec: mujoco.MjSpec, sim: SimConfig) -> None:
    """The floor plane (in the terrain body) and a light."""
    # the floor and every terrain geom live in one static body, so contact sensors and the
    # non-foot-contact termination see stairs and rough patches as they see the floor
    terrain = spec.worldbody.add_body()
    terrain.name = TERRAIN_BODY
    floor = terrain.add_geom()
    floor.name, floor.type, floor.size = "floor", mujoco.mjtGeom.mjGEOM_PLANE, [0, 0, 0.05]
    floor.contype, floor.conaffinity = FLOOR_CONTYPE, ROBOT_CONTYPE
    floor.friction = [sim.floor_friction, 0.005, 0.0001]
    floor.solref = list(sim.contact_solref)
    floor.rgba = [0.8, 0.8, 0.8, 1]
    light = spec.worldbody.add_light()
    light.pos, light.dir = [0, 0, 4], [0, 0, -1]


def add_sites(spec: mujoco.MjSpec, config: RobotSpec) -> None:
    """Sites for the config's extra frames (soles, toes, hands) the model lacks, and an IMU site
    at the base link's origin."""
    for name, fr in config.extra_frames.items():
        if spec.site(name) is not None:  # a site of the model's own
            continue
        quat = matrix_to_quat_wxyz(rpy_to_matrix(np.array(fr.rpy)))
        s = spec.body(fr.parent).add_site()
        s.name, s.pos, s.quat = name, list(fr.xyz), list(quat)
    imu = spec.body(config.base_link).add_site()
    imu.name = "base_imu"


#: Sensor layout: name -> width. Foot positions are in the base frame (`_base`) or the world
#: (`_world`); like every sensor they are of the state before a step's last substep (MuJoCo
#: evaluates sensors before integrating), so the world ones are the soles' consistent positions
#: (the base's qpos is a substep later). Contact "found" counts
#: contacts with the terrain body (floor and terrain geoms; all robot bodies, and each sole),
#: "force" is the net contact force. `com_*` are the whole robot's centre of mass (the base's
#: subtree) and its velocity, `*_xaxis_world` the sole frames' x axes (their headings).
SENSORS: tuple[tuple[str, int], ...] = (
    ("l_sole_pos_base", 3), ("r_sole_pos_base", 3), ("base_lin_vel_local", 3),
    ("base_ang_vel_local", 3), ("floor_contacts_all", 1), ("l_sole_contact", 4),
    ("r_sole_contact", 4), ("l_sole_pos_world", 3), ("r_sole_pos_world", 3),
    ("com_pos_world", 3), ("com_lin_vel_world", 3), ("l_sole_xaxis_world", 3),
    ("r_sole_xaxis_world", 3))


def sensor_xml(config: RobotSpec, feet: tuple[str, str], soles: tuple[str, str]) -> str:
    """The sensors of SENSORS; `feet`: each sole contact sensor's first object as an attribute
    (`geom1="..."`: one collision geom, `body1="..."`: every collision geom of the foot link)."""
    base = config.base_link
    return f"""<sensor>
    <framepos name="l_sole_pos_base" objtype="site" objname="{soles[0]}"
              reftype="xbody" refname="{base}"/>
    <framepos name="r_sole_pos_base" objtype="site" objname="{soles[1]}"
              reftype="xbody" refname="{base}"/>
    <velocimeter name="base_lin_vel_local" site="base_imu"/>
    <gyro name="base_ang_vel_local" site="base_imu"/>
    <contact name="floor_contacts_all" subtree1="{base}" body2="{TERRAIN_BODY}" data="found"/>
    <contact name="l_sole_contact" {feet[0]} body2="{TERRAIN_BODY}"
             data="found force" reduce="netforce"/>
    <contact name="r_sole_contact" {feet[1]} body2="{TERRAIN_BODY}"
             data="found force" reduce="netforce"/>
    <framepos name="l_sole_pos_world" objtype="site" objname="{soles[0]}"/>
    <framepos name="r_sole_pos_world" objtype="site" objname="{soles[1]}"/>
    <subtreecom name="com_pos_world" body="{base}"/>
    <subtreelinvel name="com_lin_vel_world" body="{base}"/>
    <framexaxis name="l_sole_xaxis_world" objtype="site" objname="{soles[0]}"/>
    <framexaxis name="r_sole_xaxis_world" objtype="site" objname="{soles[1]}"/>
  </sensor>"""


def _feet(config: RobotSpec):
    if config.feet is None:
        config.require("feet", "the simulator (foot contacts)")
    assert config.feet is not None
    return config.feet


def to_mjcf(spec: mujoco.MjSpec, config: RobotSpec) -> str:
    """MJCF text of the model with the sensors hmimic reads (openable in MuJoCo's viewer)."""
    f = _feet(config)
    xml = spec.to_xml()
    if config.model_format == "mjcf":  # the model's foot geoms (the spec's regex), all on the link
        feet = (f'body1="{f.left.link}"', f'body1="{f.right.link}"')
    else:  # the box fitted to the sole link's hull
        feet = (f'geom1="{f.left.link}_col"', f'geom1="{f.right.link}_col"')
    return xml.replace("</mujoco>", sensor_xml(config, feet, (f.left.sole, f.right.sole))
                       + "\n</mujoco>", 1)


def _options(spec: mujoco.MjSpec, sim: SimConfig) -> None:
    o = spec.option
    o.timestep = sim.timestep_s
    o.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{sim.integrator.upper()}")
    o.iterations, o.ls_iterations = sim.solver_iterations, sim.ls_iterations
    o.cone = getattr(mujoco.mjtCone, f"mjCONE_{sim.cone.upper()}")
    o.impratio = sim.impratio


def urdf_velocity_limits(urdf_xml: str) -> dict[str, float]:
    """Joint name -> the URDF's velocity limit [rad/s] (joints that state one)."""
    out = {}
    for j in ET.fromstring(urdf_xml).findall("joint"):
        lim = j.find("limit")
        if lim is not None and lim.get("velocity") is not None:
            out[str(j.get("name"))] = float(lim.get("velocity", "0"))
    return out


def _joints_and_actuators(spec: mujoco.MjSpec, config: RobotSpec, sim: SimConfig,
                          vrml: VrmlModel | None, velocity_limits: dict[str, float]) -> None:
    for j in spec.joints:
        if j.type != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        group = config.actuator_for(j.name)
        if sim.armature == "vrml":  # the rotor model: the spec's figure, else JAXON's VRML
            if group.armature_kgm2 is not None:
                j.armature = group.armature_kgm2
            elif vrml is not None and j.name in vrml.joints:
                j.armature = vrml.joints[j.name].armature_kgm2
        j.frictionloss = sim.joint_frictionloss
        if group.effort_nm is not None:
            j.actfrcrange = [-group.effort_nm, group.effort_nm]
        add_position_actuator(spec, j, sim.gain_for(j.name, group), sim.actuator,
                              group.velocity_rad_s or velocity_limits.get(j.name))


def add_position_actuator(spec: mujoco.MjSpec, j: mujoco.MjsJoint, gain: PdGain | ActuatorGroup,
                          law: str = "position", velocity_rad_s: float | None = None) -> None:
    """tau = kp (q* - q) - kd qdot on joint `j`, target within its range, force within its
    actfrcrange; with law `dcmotor` also within the DC motor's torque-speed envelope
    (hmimic.sim.actuators)."""
    add_actuator(spec, j, gain.kp, gain.kd, law, velocity_rad_s)


def build_model(urdf_xml: str, config: RobotSpec, sim: SimConfig, vrml: VrmlModel | None,
                hulls: Hulls) -> tuple[mujoco.MjModel, str]:
    """The compiled model and its MJCF text."""
    xml = to_mjcf(build_spec(urdf_xml, config, sim, vrml, hulls), config)
    return mujoco.MjModel.from_xml_string(xml), xml


def sole_geoms(model: mujoco.MjModel) -> tuple[list[int], list[int]]:
    """The left and right sole collision geoms: the geom of each sole contact sensor, or (a
    sensor on the foot link) every colliding geom of that link."""
    out = []
    for name in ("l_sole_contact", "r_sole_contact"):
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)
        obj = int(model.sensor_objid[sid])
        if model.sensor_objtype[sid] == mujoco.mjtObj.mjOBJ_GEOM:
            out.append([obj])
        else:
            out.append([g for g in range(model.ngeom) if model.geom_bodyid[g] == obj
                        and (model.geom_contype[g] or model.geom_conaffinity[g])])
    return out[0], out[1]


def _geom_bottom(model: mujoco.MjModel, d: mujoco.MjData, g: int) -> float:
    """Lowest z of a sole geom: a box's half height (the sole box is level in the stand pose),
    a capsule's or sphere's radius plus its half length along z."""
    z, size = float(d.geom_xpos[g][2]), model.geom_size[g]
    if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return z - size[0] - size[1] * abs(float(d.geom_xmat[g][8]))
    if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
        return z - size[0]
    return z - float(size[2])


def stand_qpos(model: mujoco.MjModel, stand_q: Array, clearance_m: float = 0.002) -> Array:
    """qpos of the stand pose at the origin, upright, soles clearance_m above z = 0."""
    d = mujoco.MjData(model)
    d.qpos[7:] = stand_q
    d.qpos[3:7] = [1, 0, 0, 0]
    mujoco.mj_kinematics(model, d)
    left, right = sole_geoms(model)
    bottom = min(_geom_bottom(model, d, g) for g in left + right)
    d.qpos[2] -= bottom - clearance_m
    return d.qpos.copy()


def geom_footprint_xy(model: mujoco.MjModel, d: mujoco.MjData, g: int) -> list[Array]:
    """Ground-plane points that bound a sole geom's footprint: a box's bottom corners, a
    capsule's two end circles (4 points each), a sphere's circle."""
    pos, rot, s = d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), model.geom_size[g]
    ring = [np.array([c, si, 0.0]) for c, si in ((1, 0), (-1, 0), (0, 1), (0, -1))]
    t = model.geom_type[g]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        pts = [pos + rot @ (np.array([x, y, -1.0]) * s) for x in (-1, 1) for y in (-1, 1)]
    elif t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = [pos + rot @ np.array([0.0, 0.0, h * s[1]]) for h in (-1, 1)]
        pts = [e + r * s[0] for e in ends for r in ring]
    elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
        pts = [pos + r * s[0] for r in ring]
    else:
        raise ValueError(f"sole geom {g}: footprint of geom type {int(t)} not supported")
    return [p[:2].copy() for p in pts]


def stand_support(model: mujoco.MjModel, qpos: Array) -> tuple[Array, Array]:
    """At `qpos`: the whole-body centre of mass (world, m) and the footprint points of both
    soles' collision geoms in the ground plane (K, 2), whose convex hull is the support
    polygon when both feet are flat on the ground."""
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    mujoco.mj_forward(model, d)
    left, right = sole_geoms(model)
    pts = [p for g in left + right for p in geom_footprint_xy(model, d, g)]
    return d.subtree_com[0].copy(), np.array(pts)
