"""The core packages never import the CLI or the stages (STYLE.md's layering)."""

import ast
from pathlib import Path

CORE = ["io", "skeleton", "robot", "retarget", "sim", "rl", "eval", "viz"]
ROOT = Path(__file__).resolve().parents[1] / "hmimic"


def test_core_does_not_import_cli_or_stages():
    offenders = []
    for pkg in CORE:
        for path in (ROOT / pkg).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                names = []
                if isinstance(node, ast.Import):
                    names = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.module:
                    names = [node.module]
                offenders += [f"{path.relative_to(ROOT)}: {n}" for n in names
                              if n.startswith(("hmimic.cli", "hmimic.stages"))]
    assert not offenders, offenders
