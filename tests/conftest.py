"""Shared fixtures. Tests that need the real data (../shared/data or $HMIMIC_DATA) skip when it
is absent, except with HMIMIC_REQUIRE_DATA=1 (CI), where they fail instead."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hmimic.io.datadir import resolve_data_dir
from hmimic.stages._robot import resolve_robot

REQUIRE = os.environ.get("HMIMIC_REQUIRE_DATA") == "1"
# The demo preset compiles the PPO loss (about 30 s once per process): torch's own switch turns
# torch.compile into a no-op for the short test runs (subprocesses inherit it); tests of the
# compiled path unset it.
os.environ.setdefault("TORCHDYNAMO_DISABLE", "1")
# Offscreen rendering in the test process, as `hmimic` itself picks it without a display (set
# before anything imports mujoco).
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")


def _data_dir() -> Path | None:
    try:
        root = resolve_data_dir()
    except Exception:
        return None
    return root if (root / "mocap").is_dir() else None


@pytest.fixture(scope="session")
def data_dir() -> Path:
    root = _data_dir()
    if root is None:
        if REQUIRE:
            pytest.fail("HMIMIC_REQUIRE_DATA=1 but no data directory with mocap/ was found")
        pytest.skip("no data directory (set HMIMIC_DATA)")
    return root


@pytest.fixture(scope="session")
def clips(data_dir: Path) -> list[Path]:
    found = sorted((data_dir / "mocap").glob("*.bvh"))
    assert len(found) >= 6, f"expected the six default clips in {data_dir / 'mocap'}"
    return found


@pytest.fixture(scope="session")
def urdf(data_dir: Path) -> Path:
    p = data_dir / "robots/JAXON_JVRC/JAXON_JVRC.urdf"
    assert p.is_file()
    return p


@pytest.fixture(scope="session")
def robot(urdf: Path):
    from hmimic.stages._robot import load_model

    return load_model(resolve_robot(urdf))


@pytest.fixture(scope="session")
def walk_bvh(data_dir: Path) -> Path:
    return data_dir / "mocap/cmu_02_01_walk.bvh"


@pytest.fixture(scope="session")
def retargeted(data_dir: Path, urdf: Path, tmp_path_factory) -> Path:
    """Index of a small retargeted dataset (walk + crouch walk + stand), made once."""
    from hmimic.retarget.config import RetargetConfig
    from hmimic.stages.retarget import run_retarget

    out = tmp_path_factory.mktemp("retargeted")
    clips = [data_dir / "mocap/cmu_02_01_walk.bvh", data_dir / "mocap/cmu_136_10_crouch_walk.bvh"]
    _, index = run_retarget(clips, resolve_robot(urdf), out, RetargetConfig(filmstrip=False),
                            keep_flagged=True, stand_seconds=2.0)
    return index


@pytest.fixture(scope="session")
def sim_model(urdf: Path):
    from hmimic.sim.config import SimConfig
    from hmimic.stages._sim import load_sim

    robot, model, _ = load_sim(resolve_robot(urdf), SimConfig())
    return robot, model
