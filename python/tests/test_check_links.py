"""scripts/check_links.py finds dead relative links and anchors, and passes on the repository."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[2]


def checker() -> ModuleType:
    spec = importlib.util.spec_from_file_location("check_links", ROOT / "scripts" / "check_links.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dead_links_are_found(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    links = checker()
    monkeypatch.setattr(links, "ROOT", tmp_path)
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "b.md").write_text("# B title\n\n## The paper's run (`x`)\n")
    (tmp_path / "a.md").write_text(
        "# A\n\n[ok](docs/b.md#the-papers-run-x) [ok](docs/) [ok](#a) [web](https://example.invalid)\n"
        "[dead](docs/c.md) [anchor](docs/b.md#nope) `[code](gone.md)`\n\n```\n[fenced](gone.md)\n```\n"
    )
    dead = links.check(["a.md", "docs/b.md"], {"a.md", "docs/b.md"})
    assert [d.split(" ")[1] for d in dead] == ["(docs/c.md)", "(docs/b.md#nope)"]


def test_the_repository_has_no_dead_links() -> None:
    links = checker()
    known = set(links.tracked())
    assert links.check(sorted(p for p in known if p.endswith(".md")), known) == []
