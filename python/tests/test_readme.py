"""The Python examples of the READMEs and of docs/*.md run as written (so they cannot go stale)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import List, Tuple

import pytest

ROOT = Path(__file__).resolve().parents[2]


def blocks() -> List[Tuple[str, str]]:
    """(name, code) of every ```python block of README.md, python/README.md and docs/*.md."""
    out = []
    for readme in [ROOT / "README.md", ROOT / "python" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        found = re.findall(r"^```python\n(.*?)^```", readme.read_text(), flags=re.S | re.M)
        out += [(f"{readme.relative_to(ROOT)}#{i}", code) for i, code in enumerate(found)]
    return out


def test_the_readmes_have_examples() -> None:
    assert len(blocks()) >= 6


@pytest.mark.parametrize("name, code", blocks(), ids=[n for n, _ in blocks()])
def test_readme_example_runs(name: str, code: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if "sklearn" in code:
        pytest.importorskip("sklearn")
    if "pandas" in code:
        pytest.importorskip("pandas")
    monkeypatch.chdir(tmp_path)  # the examples save model files
    exec(compile(code, name, "exec"), {"__name__": "__readme__"})
