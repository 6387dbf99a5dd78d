"""Checks of a robot model file (URDF or MJCF) before pinocchio reads it: the mistakes that
pinocchio accepts silently or reports without a line (negative or zero masses and inertias on
moving links, joint limits with lower > upper, a link with two parents or a kinematic cycle).
Every error names the file, the line and the field.

The XML is scanned with expat, which knows the line of every element."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

import numpy as np

from hmimic.errors import InputFileError


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    children: list[Element]

    def first(self, tag: str) -> Element | None:
        return next((c for c in self.children if c.tag == tag), None)

    def all(self, tag: str) -> list[Element]:
        return [c for c in self.children if c.tag == tag]


def scan_xml(path: Path, data: bytes) -> Element:
    """The element tree of an XML document, with the line of each element."""
    parser = expat.ParserCreate()
    stack: list[Element] = [Element("", {}, 0, [])]

    def start(tag: str, attrs: dict[str, str]) -> None:
        el = Element(tag, attrs, parser.CurrentLineNumber, [])
        stack[-1].children.append(el)
        stack.append(el)

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        parser.Parse(data, True)
    except expat.ExpatError as e:
        raise InputFileError(path, f"not valid XML ({expat.ErrorString(e.code)})",
                             e.lineno) from None
    if not stack[0].children:
        raise InputFileError(path, "not valid XML (no element)")
    return stack[0].children[0]


def _numbers(path: Path, el: Element, attr: str, count: int | None = None) -> list[float]:
    text = el.attrs.get(attr, "")
    try:
        vals = [float(v) for v in text.split()]
    except ValueError:
        vals = []
    if not vals or (count is not None and len(vals) != count) or \
            not all(math.isfinite(v) for v in vals):
        raise InputFileError(path, f"<{el.tag}> {attr}={text!r}: expected "
                             f"{count or 'some'} finite number(s)", el.line)
    return vals


def _check_inertia(path: Path, el: Element, mass: float | None, matrix: np.ndarray | None,
                   body: str, moving: bool) -> None:
    """Mass and inertia of one link/body (`el`: its inertial element)."""
    if mass is not None and (mass < 0 or (mass == 0 and moving)):
        what = "negative" if mass < 0 else "zero on a moving link"
        raise InputFileError(path, f"field 'mass' of {body!r}: {mass:g} kg ({what}); masses "
                             "must be positive", el.line)
    if matrix is None:
        return
    if float(np.linalg.eigvalsh(matrix).min()) < -1e-12:
        raise InputFileError(path, f"field 'inertia' of {body!r}: not positive semi-definite "
                             "(negative moment of inertia)", el.line)
    if moving and not np.any(np.diag(matrix) > 0):
        raise InputFileError(path, f"field 'inertia' of {body!r}: zero on a moving link",
                             el.line)


def _check_limits(path: Path, el: Element, lower: float, upper: float, joint: str,
                  field: str) -> None:
    if lower > upper:
        raise InputFileError(path, f"field {field!r} of joint {joint!r}: lower {lower:g} > "
                             f"upper {upper:g}", el.line)


def _urdf_tree(path: Path, root: Element) -> dict[str, tuple[str, Element]]:
    """link -> (parent link, joint element); a second parent or a cycle is an error."""
    links = {el.attrs.get("name", ""): el for el in root.all("link")}
    parent_of: dict[str, tuple[str, Element]] = {}
    for j in root.all("joint"):
        name = j.attrs.get("name", "?")
        ends = [(c.tag, c.attrs.get("link", "")) for c in j.children if c.tag in ("parent",
                                                                               "child")]
        for tag, link in ends:
            if link not in links:
                raise InputFileError(path, f"field '{tag}' of joint {name!r}: no link "
                                     f"{link!r}", j.line)
        parent, child = dict(ends).get("parent"), dict(ends).get("child")
        if parent is None or child is None:
            raise InputFileError(path, f"joint {name!r} needs <parent> and <child>", j.line)
        if child in parent_of:
            raise InputFileError(path, f"field 'child' of joint {name!r}: link {child!r} already "
                                 f"has a parent joint (kinematic cycle or second parent)", j.line)
        cur = parent  # the joint closing a cycle: its child is above its parent
        while cur in parent_of and cur != child:
            cur = parent_of[cur][0]
        if cur == child:
            raise InputFileError(path, f"joint {name!r}: kinematic cycle (link {child!r} is "
                                 f"above its parent {parent!r})", j.line)
        parent_of[child] = (parent, j)
    return parent_of


def check_urdf(path: Path, root: Element) -> None:
    if root.tag != "robot":
        raise InputFileError(path, f"root element is <{root.tag}>, expected <robot>", root.line)
    parent_of = _urdf_tree(path, root)
    for j in root.all("joint"):
        limit = j.first("limit")
        if limit is not None and j.attrs.get("type") in ("revolute", "prismatic") and \
                "lower" in limit.attrs and "upper" in limit.attrs:
            lo, hi = (_numbers(path, limit, a, 1)[0] for a in ("lower", "upper"))
            _check_limits(path, limit, lo, hi, j.attrs.get("name", "?"), "limit")
    for link in root.all("link"):
        inertial, name = link.first("inertial"), link.attrs.get("name", "?")
        if inertial is None:
            continue
        joint = parent_of.get(name, ("", None))[1]
        moving = joint is not None and joint.attrs.get("type", "fixed") != "fixed"
        m_el, i_el = inertial.first("mass"), inertial.first("inertia")
        mass = _numbers(path, m_el, "value", 1)[0] if m_el is not None else None
        _check_inertia(path, m_el if m_el is not None else inertial, mass, None, name,
                       moving)
        if i_el is not None:
            v = {a: _numbers(path, i_el, a, 1)[0] for a in ("ixx", "iyy", "izz", "ixy", "ixz",
                                                             "iyz") if a in i_el.attrs}
            m = np.array([[v.get("ixx", 0), v.get("ixy", 0), v.get("ixz", 0)],
                          [v.get("ixy", 0), v.get("iyy", 0), v.get("iyz", 0)],
                          [v.get("ixz", 0), v.get("iyz", 0), v.get("izz", 0)]], dtype=float)
            _check_inertia(path, i_el, None, m, name, moving)


def _mjcf_bodies(el: Element) -> list[Element]:
    out = []
    for c in el.children:
        if c.tag == "body":
            out.append(c)
        out += _mjcf_bodies(c)
    return out


def _mjcf_inertia(path: Path, inertial: Element) -> np.ndarray | None:
    if "diaginertia" in inertial.attrs:
        return np.diag(_numbers(path, inertial, "diaginertia", 3))
    if "fullinertia" in inertial.attrs:
        xx, yy, zz, xy, xz, yz = _numbers(path, inertial, "fullinertia", 6)
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return None


def check_mjcf(path: Path, root: Element) -> None:
    if root.tag != "mujoco":
        raise InputFileError(path, f"root element is <{root.tag}>, expected <mujoco>", root.line)
    for body in _mjcf_bodies(root):
        name = body.attrs.get("name", "?")
        moving = any(c.tag in ("joint", "freejoint") for c in body.children)
        for j in body.all("joint"):
            if "range" in j.attrs:
                lo, hi = _numbers(path, j, "range", 2)
                _check_limits(path, j, lo, hi, j.attrs.get("name", "?"), "range")
        inertial = body.first("inertial")
        if inertial is not None:
            mass = _numbers(path, inertial, "mass", 1)[0] if "mass" in inertial.attrs else None
            _check_inertia(path, inertial, mass, _mjcf_inertia(path, inertial), name, moving)


def check_model_file(path: Path, model_format: str) -> None:
    """Check a URDF ("urdf") or MJCF ("mjcf") file; raises InputFileError naming the line."""
    root = scan_xml(path, path.read_bytes())
    (check_mjcf if model_format == "mjcf" else check_urdf)(path, root)
