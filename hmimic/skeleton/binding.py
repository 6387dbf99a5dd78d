"""Unified primitive-skeleton binding (HumanMimic, Sec. "Motion Retargeting").

Given n user-chosen key joints as (source joint, robot frame) pairs, both kinematic trees are
reduced to a common *primitive skeleton* that keeps one bone between successive key joints; each
bone k gets the length ratio s_k = robot length / source length, measured in the rest poses
(BVH offsets; the robot's nominal configuration). End effectors (wrists, soles, head) get the
rotation offset between source and robot rest frames for the retarget stage's pose goal.

Pure functions of arrays and names: the stage layer loads files and builds the inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hmimic.errors import ConfigError, UnknownNameError
from hmimic.skeleton.rotations import rotation_between

Array = NDArray[np.float64]


class BindingError(ConfigError):
    """A binding that cannot be built; `joint` names the source joint at fault, if one is."""

    def __init__(self, message: str, joint: str | None = None) -> None:
        super().__init__(message)
        self.joint = joint


@dataclass(frozen=True)
class TreeSide:
    """One side of the binding: rest-pose positions/rotations and ancestry of named nodes."""

    label: str  # "source" or "robot", for messages
    names: tuple[str, ...]  # every node that may be chosen
    rest_pos_m: dict[str, Array]  # node -> (3,) world position in the rest pose [m]
    rest_rot: dict[str, Array]  # node -> (3, 3) world rotation in the rest pose
    ancestors: dict[str, tuple[str, ...]]  # node -> ancestors, nearest first


@dataclass(frozen=True)
class KeyJoint:
    source: str
    robot: str
    role: str | None
    parent: int  # index of the primitive parent key joint, -1 for the root


@dataclass(frozen=True)
class Bone:
    """One bone of the primitive skeleton. `carrier` is the source joint whose frame holds the
    child key joint; `align_rot` turns the source rest direction of the bone (facing-aligned)
    into the robot's rest direction, for the rest-aligned coordinate transformation."""

    name: str
    parent: int
    child: int
    source_length_m: float
    robot_length_m: float
    ratio: float
    carrier: str = ""
    align_rot: Array = field(default_factory=lambda: np.eye(3))


@dataclass(frozen=True)
class EndEffector:
    """Pose goal: R_robot(t) = R_facing @ R_source(t) @ rot_offset (world rotations);
    p_robot(t) = p_anchor(t) + R_robot(t) @ offset_m, with p_anchor the retargeted key joint."""

    name: str
    source: str
    robot_frame: str
    anchor: int
    rot_offset: Array  # (3, 3)
    offset_m: Array  # (3,) EE frame origin relative to the anchor, in the EE frame [m]


@dataclass(frozen=True)
class Binding:
    key_joints: tuple[KeyJoint, ...]
    bones: tuple[Bone, ...]
    end_effectors: tuple[EndEffector, ...]
    facing_rot: Array  # (3, 3): source world -> world in which the source faces +X, left +Y
    leg_ratio: float  # robot / source hip-knee-ankle length, mean of both legs


def _nearest_key_ancestor(side: TreeSide, node: str, keys: dict[str, int]) -> int:
    for a in side.ancestors[node]:
        if a in keys:
            return keys[a]
    return -1


def _primitive_parents(pairs: list[tuple[str, str, str | None]], src: TreeSide,
                       rob: TreeSide) -> list[int]:
    src_keys = {s: i for i, (s, _, _) in enumerate(pairs)}
    rob_keys = {r: i for i, (_, r, _) in enumerate(pairs)}
    parents = []
    for s, r, _ in pairs:
        ps, pr = _nearest_key_ancestor(src, s, src_keys), _nearest_key_ancestor(rob, r, rob_keys)
        if ps != pr:
            name = lambda k: "none (root)" if k < 0 else f"{pairs[k][0]}/{pairs[k][1]}"  # noqa: E731
            raise ConfigError(
                f"key joint {s}/{r}: the trees disagree on its parent key joint (source: "
                f"{name(ps)}, robot: {name(pr)}); the key joints must be in the same order "
                "along both kinematic trees")
        parents.append(ps)
    roots = [i for i, p in enumerate(parents) if p < 0]
    if len(roots) != 1:
        listed = ", ".join(f"{pairs[i][0]}/{pairs[i][1]}" for i in roots)
        raise ConfigError(f"the primitive skeleton needs exactly one root key joint, got: {listed}")
    return parents


def _check_pairs(pairs: list[tuple[str, str, str | None]], src: TreeSide, rob: TreeSide) -> None:
    if len(pairs) < 2:
        raise ConfigError("a binding needs at least two key joints")
    for side, k in ((src, 0), (rob, 1)):
        seen: set[str] = set()
        for p in pairs:
            name = p[0] if k == 0 else p[1]
            if name not in side.rest_pos_m:
                raise UnknownNameError(f"{side.label} joint" if k == 0 else "robot frame",
                                       name, side.names, "binding")
            if name in seen:
                raise ConfigError(f"binding: {side.label} name {name!r} is bound twice")
            seen.add(name)


def _facing(pairs, src: TreeSide) -> Array:
    """Rotation about Z that turns the source rest pose to face +X (left = +Y)."""
    roles = {role: s for s, _, role in pairs if role}
    if "l_hip" not in roles or "r_hip" not in roles:
        return np.eye(3)
    left = src.rest_pos_m[roles["l_hip"]] - src.rest_pos_m[roles["r_hip"]]
    left = np.array([left[0], left[1], 0.0])
    if np.linalg.norm(left) < 1e-9:
        raise ConfigError("binding: the source hips coincide in the rest pose; cannot find facing")
    left /= np.linalg.norm(left)
    up = np.array([0.0, 0.0, 1.0])
    forward = np.cross(left, up)
    return np.stack([forward, left, up])


def build_binding(pairs: list[tuple[str, str, str | None]], effectors: list[tuple[str, str, str]],
                  src: TreeSide, rob: TreeSide) -> Binding:
    """Bind source and robot trees.

    pairs: (source joint, robot frame, role or None) per key joint, in any order.
    effectors: (name, source joint of a key joint, robot frame) per end effector.
    """
    _check_pairs(pairs, src, rob)
    parents = _primitive_parents(pairs, src, rob)
    order = _topological(parents)
    pairs = [pairs[i] for i in order]
    remap = {old: new for new, old in enumerate(order)}
    parents = [remap[parents[i]] if parents[i] >= 0 else -1 for i in order]
    keys = tuple(KeyJoint(s, r, role, p) for (s, r, role), p in zip(pairs, parents, strict=True))
    facing = _facing(pairs, src)
    bones = tuple(_bone(keys, i, src, rob, facing) for i in range(len(keys)) if parents[i] >= 0)
    ees = tuple(_end_effector(keys, e, src, rob, facing) for e in effectors)
    return Binding(keys, bones, ees, facing, _leg_ratio(keys, bones))


def _topological(parents: list[int]) -> list[int]:
    order: list[int] = []
    def visit(i: int) -> None:
        if i in order:
            return
        if parents[i] >= 0:
            visit(parents[i])
        order.append(i)
    for i in range(len(parents)):
        visit(i)
    return order


def _bone(keys, i: int, src: TreeSide, rob: TreeSide, facing: Array) -> Bone:
    k, p = keys[i], keys[keys[i].parent]
    ls = float(np.linalg.norm(src.rest_pos_m[k.source] - src.rest_pos_m[p.source]))
    lr = float(np.linalg.norm(rob.rest_pos_m[k.robot] - rob.rest_pos_m[p.robot]))
    if ls < 1e-6:
        raise BindingError(f"binding: bone {p.source} -> {k.source} has zero length in the "
                           f"source skeleton (OFFSET of joint {k.source} and the joints above "
                           "it); choose key joints that are apart", joint=k.source)
    if lr < 1e-6:
        raise ConfigError(f"binding: bone {p.robot} -> {k.robot} has zero length on the robot")
    name = f"{p.role or p.source}->{k.role or k.source}"
    u_src = facing @ (src.rest_pos_m[k.source] - src.rest_pos_m[p.source])
    u_rob = rob.rest_pos_m[k.robot] - rob.rest_pos_m[p.robot]
    carrier = src.ancestors[k.source][0] if src.ancestors[k.source] else k.source
    # Only girdle bones (from a branch point: pelvis, chest) and the feet (ankle -> toe) are
    # aligned: their rest directions are morphology (hip width, shoulder offsets, foot shape).
    # Limb bones keep their world direction, as in the paper, since their rest directions are
    # postures (T-pose against arms down).
    branch = sum(1 for x in keys if x.parent == k.parent) > 1
    leaf = not any(x.parent == i for x in keys) and k.role not in ("head",)
    foot = leaf and k.role is not None and k.role.endswith("_toe")
    align = rotation_between(u_src, u_rob) if branch or foot else np.eye(3)
    return Bone(name, k.parent, i, ls, lr, lr / ls, carrier, align)


def _end_effector(keys, eff: tuple[str, str, str], src: TreeSide, rob: TreeSide,
                  facing: Array) -> EndEffector:
    name, source, frame = eff
    anchor = next((i for i, k in enumerate(keys) if k.source == source), None)
    if anchor is None:
        raise UnknownNameError("key joint (end-effector anchor)", source,
                               [k.source for k in keys], f"binding: end effector {name}")
    if frame not in rob.rest_pos_m:
        raise UnknownNameError("robot frame", frame, rob.names, f"binding: end effector {name}")
    k = keys[anchor]
    r_align = np.eye(3)
    if k.parent >= 0:  # align the bone into the anchor, so rest postures may differ (T vs A pose)
        p = keys[k.parent]
        u_src = facing @ (src.rest_pos_m[k.source] - src.rest_pos_m[p.source])
        u_rob = rob.rest_pos_m[k.robot] - rob.rest_pos_m[p.robot]
        r_align = rotation_between(u_rob, u_src)
    r_src0 = facing @ src.rest_rot[source]
    r_rob0 = rob.rest_rot[frame]
    rot_offset = r_src0.T @ r_align @ r_rob0
    offset = r_rob0.T @ (rob.rest_pos_m[frame] - rob.rest_pos_m[k.robot])
    return EndEffector(name, source, frame, anchor, rot_offset, offset)


def _leg_ratio(keys, bones) -> float:
    by_role = {keys[b.child].role: b for b in bones}
    legs = []
    for side in ("l", "r"):
        found = [by_role.get(f"{side}_knee"), by_role.get(f"{side}_ankle")]
        chain = [b for b in found if b is not None]
        if len(chain) == 2:
            robot_len = sum(b.robot_length_m for b in chain)
            legs.append(robot_len / sum(b.source_length_m for b in chain))
    if legs:
        return float(np.mean(legs))
    return float(np.median([b.ratio for b in bones]))


def scaled_primitive(binding: Binding, src_key_pos_m: Array, root_pos_m: Array,
                     carrier_rot: Array | None = None) -> Array:
    """Key-joint positions on the robot: the source's vectors between successive key joints,
    rotated by facing_rot, scaled by s_k and re-summed along the chains from `root_pos_m`.

    src_key_pos_m: (F, n, 3) source key-joint world positions (key-joint order of the binding);
    root_pos_m: (F, 3) where the root key joint is placed. Returns (F, n, 3) [m].
    carrier_rot: None for the paper's transformation r_k = s_k r'_k; or (F, n, 3, 3) world
    rotations of each key joint's carrier (facing-aligned), for the rest-aligned variant
    r_k = s_k R_c A_k R_c^T r'_k, which maps the source rest pose onto the robot's rest pose.
    """
    src = np.asarray(src_key_pos_m, dtype=np.float64) @ binding.facing_rot.T
    out = np.empty_like(src)
    bones = {b.child: b for b in binding.bones}
    for i, k in enumerate(binding.key_joints):  # topological order: parents first
        if k.parent < 0:
            out[:, i] = root_pos_m
            continue
        v = src[:, i] - src[:, k.parent]
        if carrier_rot is not None:
            rc = carrier_rot[:, i]
            local = np.einsum("fba,fb->fa", rc, v)  # R_c^T v
            v = np.einsum("fab,fb->fa", rc, local @ bones[i].align_rot.T)
        out[:, i] = out[:, k.parent] + bones[i].ratio * v
    return out
