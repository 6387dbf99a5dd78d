"""Robot model files: URDF text without geometry, pinocchio models from URDF or MJCF, the
OpenHRP VRML main model (rotor data) and convex-hull files. Parsing of the VRML text lives in
`hmimic.robot.vrml`; the reduction to actuated joints in `hmimic.robot.model`."""

from __future__ import annotations

import functools
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hmimic.errors import InputFileError
from hmimic.io.model_check import check_model_file
from hmimic.robot.vrml import VrmlModel, parse_vrml_model


def _existing(path: str | Path) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, "file not found")
    return p


def urdf_without_geometry(path: str | Path) -> str:
    """URDF text with <visual> and <collision> removed, so absent meshes do not matter."""
    p = _existing(path)
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as e:
        raise InputFileError(p, f"not valid XML ({e.msg})", e.position[0]) from None
    if root.tag != "robot":
        raise InputFileError(p, f"root element is <{root.tag}>, expected <robot>")
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    return ET.tostring(root, encoding="unicode")


def read_pinocchio_model(model_format: str, path: str | Path) -> pin.Model:
    """Every joint of a URDF or MJCF file on a free-flyer root (URDF: added; MJCF: its own
    free joint, which must exist)."""
    p = _existing(path)
    check_model_file(p, model_format)
    if model_format == "mjcf":
        try:
            full = pin.buildModelFromMJCF(str(p))
        except (RuntimeError, ValueError) as e:
            raise InputFileError(p, f"pinocchio cannot build the model ({_one_line(e)})") \
                from None
        if full.njoints < 2 or full.joints[1].shortname() != "JointModelFreeFlyer":
            raise InputFileError(p, "the MJCF's root body has no free joint")
        return full
    xml = urdf_without_geometry(p)
    try:
        return pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as e:
        raise InputFileError(p, f"pinocchio cannot build the model ({_one_line(e)})") from None


def _one_line(e: Exception) -> str:
    return " ".join(str(e).split())


def read_vrml_model(path: str | Path) -> VrmlModel:
    p = _existing(path)
    return parse_vrml_model(p.read_text(encoding="latin-1"), str(p))


def read_hull(path: str | Path) -> NDArray[np.float64]:
    """Vertices (N, 3) [m] of a convex-hull VRML file (all `point [...]` lists, link frame)."""
    p = _existing(path)
    text = p.read_text(encoding="latin-1")
    pts: list[float] = []
    for m in re.finditer(r"point\s*\[([^\]]*)\]", text):
        pts.extend(float(v) for v in m.group(1).replace(",", " ").split())
    if not pts or len(pts) % 3:
        raise InputFileError(p, "no 'point [...]' vertex list found")
    return np.asarray(pts, dtype=np.float64).reshape(-1, 3)


def hull_file(hull_dir: Path | None, link: str) -> Path | None:
    if hull_dir is None:
        return None
    for cand in (f"{link}.wrl", f"{link}_JVRC.wrl", f"{link}_detail.wrl"):
        if (hull_dir / cand).is_file():
            return hull_dir / cand
    return None


def read_hulls(hull_dir: Path | None, links: list[str]) -> dict[str, NDArray[np.float64]]:
    """Hull vertices of every link that has a hull file in `hull_dir`."""
    out = {}
    for link in links:
        f = hull_file(hull_dir, link)
        if f is not None:
            out[link] = read_hull(f)
    return out


@functools.lru_cache(maxsize=4)  # both feet, every clip: one compile (meshes and all) per file
def _mjcf_model(path: str, mtime_ns: int) -> Any:
    import mujoco

    try:
        return mujoco.MjModel.from_xml_path(path)
    except ValueError as e:
        raise InputFileError(Path(path), f"MuJoCo cannot load the model ({_one_line(e)})") from None


def mjcf_geom_points(path: str | Path, body: str, pattern: str) -> NDArray[np.float64]:
    """Extreme points (N, 3) [m], in `body`'s frame, of the MJCF's collision geoms on that body
    whose names match `pattern` (capsule and box ends widened by their radius / half sizes in x
    and y): the outline of a foot made of primitives."""
    import mujoco

    p = _existing(path)
    m = _mjcf_model(str(p), p.stat().st_mtime_ns)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    if bid < 0:
        raise InputFileError(p, f"no body {body!r} (robot spec feet.*.link)")
    pts = []
    for g in range(m.ngeom):
        name = m.geom(g).name
        if m.geom_bodyid[g] != bid or not re.fullmatch(pattern, name):
            continue
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, m.geom_quat[g])
        axis, size = rot.reshape(3, 3)[:, 2], m.geom_size[g]
        half = size[1] if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0
        r = size[0]
        for end in (-half, half):
            c = m.geom_pos[g] + end * axis
            pts += [c + np.array([dx, dy, -r]) for dx in (-r, r) for dy in (-r, r)]
    if not pts:
        raise InputFileError(p, f"no geom on body {body!r} matches {pattern!r} (robot spec "
                             "feet.*.geoms)")
    return np.asarray(pts)
