"""Every bench/ script that README.md and docs/*.md cite exists, so the commands they print stay runnable."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def cited_scripts() -> set[str]:
    text = "".join(p.read_text(encoding="utf-8") for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))])
    return set(re.findall(r"bench/[a-z_]*\.py", text))


def test_cited_bench_scripts_exist():
    cited = cited_scripts()
    assert len(cited) > 10                                   # the pattern still finds the citations
    assert sorted(p for p in cited if not (ROOT / p).is_file()) == []
