"""Every artifact's metadata block records the numerical packages that made it."""

from __future__ import annotations

import mujoco
import numpy as np

from hmimic.io.artifacts import RECORDED_PACKAGES, make_meta


def test_meta_records_package_versions(tmp_path):
    f = tmp_path / "x.txt"
    f.write_text("x")
    meta = make_meta({"a": 1}, {"x": f})
    pk = meta["packages"]
    assert set(pk) == {"python", "machine", *RECORDED_PACKAGES}
    assert pk["numpy"] == np.__version__ and pk["mujoco"] == mujoco.__version__
    assert meta["inputs"]["x"]["sha256"] == (
        "2d711642b726b04401627ca9fbac32f5c8530fb1903cc4db02258717921a4881")
