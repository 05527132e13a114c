"""docs/architecture.md stays true: every module and folder it names exists."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"


def test_every_path_the_map_names_exists():
    named = set(re.findall(r"`((?:demokit|effects|tests|docs)/[\w/.*-]*)`", DOC.read_text()))
    assert len(named) > 20
    missing = sorted(p for p in named if "*" not in p and not (ROOT / p).exists())
    assert not missing, f"docs/architecture.md names files that do not exist: {missing}"
