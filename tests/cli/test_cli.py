"""The CLI through typer's CliRunner: summaries, one-line errors with exit code 2."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from hmimic.cli.main import app
from tests.io.test_bvh import malformed_cases

runner = CliRunner()


def test_bind_writes_artifact_png_and_summary(walk_bvh, urdf, tmp_path):
    out, summ = tmp_path / "walk.binding.json", tmp_path / "s.json"
    res = runner.invoke(app, ["bind", str(walk_bvh), str(urdf), "-o", str(out),
                              "--summary", str(summ)])
    assert res.exit_code == 0, res.output
    assert "LeftUpLeg" in res.output and "s_k" in res.output
    s = json.loads(summ.read_text())
    assert s["output"] == str(out) and out.is_file() and out.with_suffix(".png").is_file()
    assert ["Hips", "BODY"] in s["key_joints"]
    bone = s["bones"][0]
    assert set(bone) >= {"name", "source_length_m", "robot_length_m", "ratio"}
    assert {e["name"] for e in s["end_effectors"]} == {"l_wrist", "r_wrist", "l_ankle",
                                                       "r_ankle", "head"}


def test_bind_default_robot_from_data_dir(walk_bvh, data_dir, tmp_path):
    out = tmp_path / "b.json"
    res = runner.invoke(app, ["bind", str(walk_bvh), "-o", str(out), "--no-plot",
                              "--data-dir", str(data_dir)])
    assert res.exit_code == 0, res.output
    assert out.is_file() and not out.with_suffix(".png").exists()


def test_malformed_bvh_gives_one_line_exit_2_and_writes_nothing(walk_bvh, urdf, tmp_path):
    for name, (text, fragment, line) in malformed_cases(walk_bvh).items():
        bvh = tmp_path / f"{name}.bvh"
        bvh.write_text(text)
        out = tmp_path / "out" / f"{name}.json"
        res = runner.invoke(app, ["bind", str(bvh), str(urdf), "-o", str(out)])
        assert res.exit_code == 2, (name, res.output)
        err = res.stderr.strip()
        assert "Traceback" not in res.output and len(err.splitlines()) == 1, err
        assert str(bvh) in err and fragment in err
        if line is not None:
            assert f"{bvh}:{line}:" in err
        assert not out.exists() and not out.with_suffix(".png").exists()
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_bad_options_and_files_exit_2(walk_bvh, urdf, tmp_path):
    cases = [
        (["bind", str(tmp_path / "missing.bvh"), str(urdf)], "file not found"),
        (["bind", str(walk_bvh), str(tmp_path / "missing.urdf")], "file not found"),
        (["bind", str(walk_bvh), str(urdf), "--unit", "furlong"], "unit"),
        (["bind", str(walk_bvh), str(urdf), "--binding", str(tmp_path / "no.yaml")],
         "binding map not found"),
    ]
    for args, fragment in cases:
        res = runner.invoke(app, args + ["-o", str(tmp_path / "x.json")])
        assert res.exit_code == 2, res.output
        assert fragment in res.output and "Traceback" not in res.output
        assert not (tmp_path / "x.json").exists()


def test_data_list_and_robot_info(data_dir):
    res = runner.invoke(app, ["data", "list", "--data-dir", str(data_dir)])
    assert res.exit_code == 0, res.output
    assert "cmu_02_01_walk.bvh" in res.output and "CC BY-SA 4.0" in res.output
    res = runner.invoke(app, ["robot", "info", "--data-dir", str(data_dir)])
    assert res.exit_code == 0, res.output
    assert "31 actuated joints" in res.output and "131.7 kg" in res.output


def test_missing_data_dir_is_a_clear_error(tmp_path):
    res = runner.invoke(app, ["data", "list", "--data-dir", str(tmp_path / "nothing")])
    assert res.exit_code == 2 and "hmimic data fetch" in res.output


def test_set_overrides_parse_yaml_values_and_bare_exponents():
    from hmimic.cli._common import parse_overrides

    got = parse_overrides(["lr_min=1e-5", "env.num_envs=8", "loss=wgan-sb",
                           "env.randomization.push_interval_s=[2.0, 5.0]", "compile=true"])
    assert got == {"lr_min": 1e-5, "env": {"num_envs": 8, "randomization": {
        "push_interval_s": [2.0, 5.0]}}, "loss": "wgan-sb", "compile": True}
