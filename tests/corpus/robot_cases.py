"""Malformed robot model files: JAXON's URDF (given by file name, so the bundled JAXON spec
applies), G1's MJCF (through a spec YAML, the bundled G1 spec, whose model is the broken copy),
and spec YAMLs. Read by bind and retarget; the URDFs by train too (--robot)."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

from tests.corpus.base import Base
from tests.corpus.case import ANY_LINE, GARBAGE, Built, Case, line_of, write

URDF_STAGES = ("bind", "retarget", "train")
MJCF_STAGES = ("bind", "retarget")


def _set_attr(lines: list[str], start: str, tag: str, attr: str, value: str) -> int:
    """In the first <tag> after the line containing `start`, set attr="value" (the element may
    span lines); returns the 1-based line where the element starts."""
    i = line_of(lines, f"<{tag} ", line_of(lines, start))
    j = line_of(lines, ">", i)
    element = "\n".join(lines[i:j + 1])
    element, n = re.subn(rf'\b{attr}="[^"]*"', f'{attr}="{value}"', element, count=1)
    assert n == 1, (start, tag, attr)
    lines[i:j + 1] = element.split("\n")
    return i + 1


def _rename(text: str, old: str, new: str) -> str:
    return text.replace(f'"{old}"', f'"{new}"')


def _swap_limits(lines: list[str]) -> int:
    i = line_of(lines, "<limit", line_of(lines, '<joint name="LLEG_JOINT3"'))
    lines[i] = lines[i].replace('lower="0" upper="2.77419"', 'lower="2.77419" upper="0"')
    return i + 1


def _cycle(lines: list[str]) -> int:
    """A fixed joint from the left foot back up to BODY: BODY gets a parent, the tree a loop."""
    i = line_of(lines, "</robot>")
    lines[i:i] = ['  <joint name="FOOT_TO_BODY" type="fixed">', '    <parent link="LLEG_LINK5"/>',
                  '    <child link="BODY"/>', "  </joint>"]
    return i + 1


def _urdf(edit: Callable[[list[str]], int | None], field: str | None = None):
    def build(base: Base, folder: Path) -> Built:
        lines = base.urdf.read_text().splitlines()
        line = edit(lines)
        return Built(write(folder, base.urdf.name, "\n".join(lines) + "\n"), line=line,
                     field=field)
    return build


def _urdf_text(make: Callable[[str], str | bytes], line: int | None, field: str | None = None):
    def build(base: Base, folder: Path) -> Built:
        return Built(write(folder, base.urdf.name, make(base.urdf.read_text())), line=line,
                     field=field)
    return build


def _mjcf(edit: Callable[[list[str]], int | None], field: str | None = None):
    """A broken copy of G1's MJCF (meshes from the data directory) and a G1 spec naming it."""
    def build(base: Base, folder: Path) -> Built:
        text = base.g1_xml.read_text().replace('meshdir="assets"',
                                               f'meshdir="{base.g1_xml.parent / "assets"}"')
        lines = text.splitlines()
        line = edit(lines)
        xml = write(folder, "g1_broken.xml", "\n".join(lines) + "\n")
        spec = re.sub(r"(?m)^model: .*$", f"model: {xml}", base.g1_spec)
        return Built(xml, arg=write(folder, "g1_broken.yaml", spec), line=line, field=field)
    return build


def _truncate(lines: list[str]) -> int:
    del lines[120:]
    return ANY_LINE


def _mjcf_rename(old: str, new: str) -> Callable[[list[str]], None]:
    def edit(lines: list[str]) -> None:
        i = line_of(lines, old)
        lines[i] = lines[i].replace(old, new)
    return edit


def _spec(make: Callable[[str], str], line: int | None, field: str | None):
    def build(base: Base, folder: Path) -> Built:
        return Built(write(folder, "robot.yaml", make(base.g1_spec)), line=line, field=field)
    return build


def cases() -> list[Case]:
    u, m = URDF_STAGES, MJCF_STAGES
    return [
        Case("urdf_not_xml", "model", u, _urdf_text(lambda t: "this is no XML\n" + t, 1)),
        Case("urdf_truncated", "model", u, _urdf_text(lambda t: t[:20000], ANY_LINE)),
        Case("urdf_binary_garbage", "model", u, _urdf_text(lambda t: GARBAGE, 1)),
        Case("urdf_missing_link", "model", u, _urdf_text(
            lambda t: _rename(t, "LARM_LINK7", "LARM_LINK7_GONE"), None, "LARM_LINK7")),
        Case("urdf_missing_joint", "model", u, _urdf_text(
            lambda t: _rename(t, "LLEG_JOINT3", "LLEG_JOINT3_GONE"), None, "LLEG_JOINT3")),
        Case("urdf_zero_mass", "model", u, _urdf(
            lambda L: _set_attr(L, '<link name="LLEG_LINK3"', "mass", "value", "0"), "mass")),
        Case("urdf_negative_mass", "model", u, _urdf(
            lambda L: _set_attr(L, '<link name="RARM_LINK2"', "mass", "value", "-1.5"),
            "mass")),
        Case("urdf_negative_inertia", "model", u, _urdf(
            lambda L: _set_attr(L, '<link name="CHEST_LINK1"', "inertia", "ixx", "-0.2"),
            "inertia")),
        Case("urdf_zero_inertia", "model", u, _urdf(lambda L: [
            _set_attr(L, '<link name="LLEG_LINK2"', "inertia", a, "0")
            for a in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")][0], "zero")),
        Case("urdf_limits_swapped", "model", u, _urdf(_swap_limits, "limit")),
        Case("urdf_kinematic_cycle", "model", u, _urdf(_cycle, "cycle")),
        Case("mjcf_truncated", "model", m, _mjcf(_truncate)),
        Case("mjcf_missing_body", "model", m, _mjcf(_mjcf_rename(
            '<body name="left_wrist_yaw_link"', '<body name="left_wrist_gone"'),
            "left_wrist_yaw_link")),
        Case("mjcf_missing_joint", "model", m, _mjcf(_mjcf_rename(
            '<joint name="left_knee_joint"', '<joint name="left_knee_gone"'),
            "left_knee_joint")),
        Case("mjcf_zero_mass", "model", m, _mjcf(
            lambda L: _set_attr(L, '<body name="left_knee_link"', "inertial", "mass", "0"),
            "mass")),
        Case("mjcf_negative_inertia", "model", m, _mjcf(lambda L: _set_attr(
            L, '<body name="torso_link"', "inertial", "diaginertia", "-0.1 0.1 0.1"),
            "inertia")),
        Case("mjcf_range_swapped", "model", m, _mjcf(lambda L: _set_attr(
            L, '<body name="left_knee_link"', "joint", "range", "2.8798 -0.087267"), "range")),
        Case("spec_unknown_field", "model", m, _spec(
            lambda t: t + "\ncolour: red\n", None, "colour")),
        Case("spec_not_yaml", "model", m, _spec(
            lambda t: "name: [unitree_g1\nmodel: x.xml\n", ANY_LINE, None)),
        Case("spec_wrong_type", "model", m, _spec(
            lambda t: t.replace("termination_height_m: 0.35", "termination_height_m: low"),
            None, "termination_height_m")),
    ]
