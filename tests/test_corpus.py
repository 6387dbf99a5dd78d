"""The malformed-input corpus (tests/corpus): every stage on every file it reads exits with code
2 and ONE line `error: ...` naming the file (and the line or field, where the format has them),
without a traceback, and leaves nothing new in its output folder."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from hmimic.cli.main import app
from tests.corpus.base import Base, make_base
from tests.corpus.cases import ANY_LINE, BY_ID, CASES, Built

PAIRS = [(c.id, stage) for c in CASES for stage in c.stages]


@pytest.fixture(scope="module")
def base(tmp_path_factory, data_dir, urdf, walk_bvh) -> Base:
    return make_base(tmp_path_factory.mktemp("corpus_base"), data_dir, urdf, walk_bvh)


def command(kind: str, stage: str, b: Built, base: Base, out: Path) -> list[str]:
    """The CLI arguments that give `stage` the case's file."""
    f, a = str(b.file), str(b.arg or b.file)
    walk, urdf, index = str(base.walk), str(base.urdf), str(base.index)
    bind = ["bind", walk, "-o", str(out / "b.binding.json")]
    retarget = ["retarget", walk, "-o", str(out)]
    train = ["train", "--iterations", "1", "-o", str(out)]
    table = {
        ("bvh", "bind"): ["bind", f, urdf, "-o", str(out / "b.binding.json")],
        ("bvh", "retarget"): ["retarget", f, "--robot", urdf, "-o", str(out)],
        ("model", "bind"): bind + ["--robot", a],
        ("model", "retarget"): retarget + ["--robot", a],
        ("model", "train"): train + ["--index", index, "--robot", a],
        ("map", "bind"): bind + ["--robot", urdf, "--map", f],
        ("binding", "retarget"): retarget + ["--binding", f],
        ("config", "bind"): bind + ["--robot", urdf, "--config", f],
        ("config", "retarget"): retarget + ["--robot", urdf, "--config", f],
        ("config", "train"): train + ["--index", index, "--config", f],
        ("manifest", "retarget"): retarget + ["--robot", urdf, "--manifest", f],
        ("index", "train"): train + ["--index", a],
        ("index", "evaluate"): ["evaluate", str(base.run), "--protocol", "gait", "--index", a,
                                "-o", str(out)],
        ("run", "train"): ["train", "--resume", "--iterations", "1", "--index", index, "-o", a],
        ("run", "export"): ["export", a, "--no-onnx", "-o", str(out)],
        ("run", "evaluate"): ["evaluate", a, "--protocol", "sweep", "-o", str(out)],
    }
    return table[(kind, stage)] + list(b.extra)


def listing(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def error_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), stderr
    return lines[0]


@pytest.mark.parametrize("case_id,stage", PAIRS, ids=[f"{c}-{s}" for c, s in PAIRS])
def test_malformed_input_is_one_line_exit_2(case_id, stage, base, tmp_path):
    case = BY_ID[case_id]
    (tmp_path / "case").mkdir()
    built = case.build(base, tmp_path / "case")
    out = tmp_path / "out"
    out.mkdir()
    watched = built.arg if case.kind == "run" and stage == "train" else out
    before = listing(watched)
    res = CliRunner().invoke(app, command(case.kind, stage, built, base, out))
    assert "Traceback" not in res.output, res.output
    assert res.exit_code == 2, (res.exit_code, res.output, res.exception)
    err = error_line(res.stderr)
    assert built.file.name in err, err
    if built.line == ANY_LINE:
        assert re.search(rf"{re.escape(built.file.name)}:\d+:", err), err
    elif built.line is not None:
        assert f"{built.file.name}:{built.line}:" in err, err
    if built.field is not None:
        assert built.field in err, err
    assert listing(watched) == before, "the failed command left files behind"


def test_the_corpus_is_large_enough():
    assert len(CASES) >= 40 and len({c.kind for c in CASES}) >= 8


def test_crlf_and_bom_bvh_binds_like_the_original(walk_bvh, urdf, tmp_path):
    """CRLF line ends and a UTF-8 byte-order mark are not malformed: the same binding."""
    import json

    from hmimic.io.bvh import read_bvh

    text = walk_bvh.read_text()
    variant = tmp_path / walk_bvh.name
    variant.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode())
    a, b = read_bvh(walk_bvh), read_bvh(variant)
    assert a.joints == b.joints and (a.motion == b.motion).all()
    arts = []
    for name, bvh in (("original", walk_bvh), ("crlf_bom", variant)):
        out = tmp_path / f"{name}.binding.json"
        res = CliRunner().invoke(app, ["bind", str(bvh), str(urdf), "-o", str(out), "--no-plot"])
        assert res.exit_code == 0, res.output
        arts.append(json.loads(out.read_text()))
    for key in ("binding", "source", "robot"):
        assert arts[0][key] == arts[1][key], key
