"""The mink baseline of `hmimic bench retarget` runs on the same targets and model."""

import pytest

from hmimic.stages.bench import bench_retarget


def test_bench_retarget_compares_with_mink(data_dir, urdf):
    pytest.importorskip("mink")
    res = bench_retarget(data_dir / "mocap/cmu_136_10_crouch_walk.bvh", urdf)
    for name in ("hmimic", "mink"):
        r = res[name]
        assert r["frames_per_s"] > 0
        assert r["joint_limit_violations"] == 0
        assert r["joint_vel_limit_violations"] == 0
    assert res["hmimic"]["key_joint_err_mean_m"] <= res["mink"]["key_joint_err_mean_m"] + 0.005
