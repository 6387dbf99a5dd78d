"""The layering rules (docs/architecture.md, after ../shared/docs/STYLE.md), checked on the
source with `ast`:

- the core (io, skeleton, robot, retarget, sim, rl, eval, viz, deploy) never imports the CLI or
  the stages;
- sim never imports rl (the env knows nothing of the learner);
- no stage imports another stage; stages share code through `hmimic/stages/_*.py` modules
  and the `hmimic/stages/protocols` package (one module per evaluation protocol), which import
  no stage;
- io does not import the packages above it that read through it (skeleton may be imported by io,
  never the reverse), so there is no io <-> skeleton cycle;
- only the stages and io (the file-format readers and writers the stages call) open files; the
  other core packages take arrays, parsed mappings and plain arguments. Two named exceptions:
  the CasADi JIT's compiled-library cache, and the standalone deploy runner (it reads its own
  policy.json and is meant to be copied onto a robot).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "hmimic"
CORE = ["io", "skeleton", "robot", "retarget", "sim", "rl", "eval", "viz", "deploy"]
FILE_IO_CALLS = {"open", "read_text", "write_text", "read_bytes", "write_bytes", "savefig",
                 "read_parquet", "to_parquet", "write_table", "read_table", "from_xml_path",
                 "files"}  # importlib.resources.files
FILE_IO_MODULE_CALLS = {("torch", "save"), ("torch", "load"), ("np", "load"), ("np", "save"),
                        ("np", "savez"), ("pd", "read_parquet"), ("json", "load"),
                        ("json", "dump"), ("yaml", "safe_load_all")}
FILE_IO_ALLOWED = {"retarget/compiled.py", "deploy/runner.py"}


def _imports(path: Path) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.append(node.module)
    return out


def _files(pkg: str) -> list[Path]:
    return sorted((ROOT / pkg).rglob("*.py"))


def test_core_does_not_import_cli_or_stages():
    offenders = [f"{p.relative_to(ROOT)}: {n}" for pkg in CORE for p in _files(pkg)
                 for n in _imports(p) if n.startswith(("hmimic.cli", "hmimic.stages"))]
    assert not offenders, offenders


def test_sim_never_imports_rl():
    offenders = [f"{p.relative_to(ROOT)}: {n}" for p in _files("sim") for n in _imports(p)
                 if n.startswith("hmimic.rl")]
    assert not offenders, offenders


def test_no_stage_imports_another():
    offenders = []
    for p in _files("stages"):
        for n in _imports(p):
            if not n.startswith("hmimic.stages.") or n == f"hmimic.stages.{p.stem}":
                continue
            # shared: the _*.py modules and the protocols package (one module per evaluation
            # protocol, run by the evaluate stage)
            shared = n.rsplit(".", 1)[1].startswith("_") or \
                n.startswith("hmimic.stages.protocols")
            if not shared or p.stem.startswith("_") and not shared:
                offenders.append(f"{p.relative_to(ROOT)}: {n}")
    assert not offenders, offenders


def test_io_and_skeleton_have_no_cycle():
    offenders = [f"{p.relative_to(ROOT)}: {n}" for p in _files("skeleton") for n in _imports(p)
                 if n.startswith("hmimic.io")]
    assert not offenders, offenders


def _file_io(path: Path) -> list[str]:
    hits = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name) and f.id == "open":
            hits.append(f"open() line {node.lineno}")
        elif isinstance(f, ast.Attribute):
            base = f.value.id if isinstance(f.value, ast.Name) else None
            if (base, f.attr) in FILE_IO_MODULE_CALLS or (
                    f.attr in FILE_IO_CALLS and base not in ("np", "torch", "pd")):
                hits.append(f"{base or '...'}.{f.attr}() line {node.lineno}")
    return hits


def test_only_stages_and_io_open_files():
    offenders = []
    for pkg in CORE:
        if pkg == "io":
            continue
        for p in _files(pkg):
            rel = str(p.relative_to(ROOT))
            if rel not in FILE_IO_ALLOWED:
                offenders += [f"{rel}: {h}" for h in _file_io(p)]
    assert not offenders, offenders


def test_the_file_io_check_can_fail(tmp_path):
    """The checker itself: a core-style module that reads a file is caught."""
    p = tmp_path / "bad.py"
    p.write_text("import torch\nfrom pathlib import Path\n\n"
                 "def f(x):\n    torch.save(x, 'a.pt')\n    return Path('a').read_text()\n")
    assert len(_file_io(p)) == 2
