"""Committed model folders carry no absolute machine paths (they travel between machines)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ABSOLUTE = re.compile(r'(^|[\s"`(\'])/(work|home|root|tmp|Users|mnt|opt)/')


def test_no_absolute_paths_in_committed_models():
    offenders = []
    for p in (ROOT / "models").rglob("*"):
        if p.suffix in {".json", ".md", ".yaml", ".txt"}:
            for i, line in enumerate(p.read_text().splitlines(), 1):
                if ABSOLUTE.search(line):
                    offenders.append(f"{p.relative_to(ROOT)}:{i}")
    assert not offenders, offenders
