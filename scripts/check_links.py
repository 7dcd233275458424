#!/usr/bin/env python3
"""Check that every relative link and #anchor in every Markdown file of the repository resolves.

    python3 scripts/check_links.py            # all tracked *.md files
    python3 scripts/check_links.py FILE.md    # only these

A link resolves when its path (relative to the file, or to the repository root when it starts
with /) is a tracked (or new, not ignored) file or a directory holding one, and its #anchor, when
it has one, is a heading of the target Markdown file (GitHub's slugs) or an explicit <a name|id>. Links with a
scheme (https:, mailto:) are not fetched. Code blocks and inline code are skipped. Exits 1 and
names every dead link, with file and line, when one does not resolve. Standard library only.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path, PurePosixPath
from typing import Dict, Iterator, List, Set, Tuple

ROOT = Path(__file__).resolve().parents[1]

INLINE = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFDEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HTML = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*\"([^\"]+)\"", re.I)
ANCHOR = re.compile(r"<a\b[^>]*?\b(?:name|id)\s*=\s*\"([^\"]+)\"", re.I)
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def tracked() -> List[str]:
    out = subprocess.run(
        ["git", "-C", str(ROOT), "ls-files", "-z", "--cached", "--others", "--exclude-standard"], check=True, capture_output=True, text=True
    ).stdout
    return [p for p in out.split("\0") if p]


def prose(text: str) -> Iterator[Tuple[int, str]]:
    """(line number, line) outside fenced code blocks, with inline code blanked."""
    fence = ""
    for n, line in enumerate(text.splitlines(), 1):
        m = re.match(r"^\s{0,3}(`{3,}|~{3,})", line)
        if m:
            mark = m.group(1)
            if not fence:
                fence = mark
                continue
            if mark[0] == fence[0] and len(mark) >= len(fence) and not line.strip()[len(mark):]:
                fence = ""
                continue
        if fence:
            continue
        yield n, re.sub(r"(`+)(.+?)\1", lambda c: " " * len(c.group(0)), line)


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links: their text
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path, cache: Dict[Path, Set[str]]) -> Set[str]:
    if path not in cache:
        found: Set[str] = set()
        seen: Dict[str, int] = {}
        text = path.read_text(encoding="utf-8")
        for _, line in prose(text):
            found.update(ANCHOR.findall(line))
        fence = ""
        for line in text.splitlines():
            m = re.match(r"^\s{0,3}(`{3,}|~{3,})", line)
            if m:
                fence = "" if fence else m.group(1)
                continue
            h = HEADING.match(line)
            if h and not fence:
                s = slug(h.group(2))
                k = seen.get(s, 0)
                seen[s] = k + 1
                found.add(s if k == 0 else f"{s}-{k}")
        cache[path] = found
    return cache[path]


def check(files: List[str], known: Set[str]) -> List[str]:
    dirs = {str(PurePosixPath(p).parent) for p in known}
    dirs |= {str(d) for p in known for d in PurePosixPath(p).parents}
    cache: Dict[Path, Set[str]] = {}
    dead = []
    for name in files:
        md = ROOT / name
        for n, line in prose(md.read_text(encoding="utf-8")):
            targets = INLINE.findall(line) + HTML.findall(line)
            ref = REFDEF.match(line)
            if ref:
                targets.append(ref.group(1))
            for target in targets:
                if SCHEME.match(target) or target.startswith("//"):
                    continue
                path, _, frag = target.partition("#")
                path = path.split("?")[0]
                if path:
                    base = PurePosixPath() if path.startswith("/") else PurePosixPath(name).parent
                    rel = PurePosixPath(*[p for p in (base / path.lstrip("/")).parts])
                    parts: List[str] = []
                    for p in rel.parts:
                        if p == "..":
                            if not parts:
                                parts = ["<outside>"]
                                break
                            parts.pop()
                        elif p != ".":
                            parts.append(p)
                    resolved = "/".join(parts) if parts else "."
                else:
                    resolved = name
                where = f"{name}:{n}: ({target})"
                if resolved not in known and resolved not in dirs:
                    dead.append(f"{where} no tracked file or directory {resolved}")
                    continue
                if frag and resolved.endswith(".md") and resolved in known:
                    if frag.lower() not in anchors(ROOT / resolved, cache):
                        dead.append(f"{where} no heading #{frag} in {resolved}")
    return dead


def main(argv: List[str]) -> int:
    known = set(tracked())
    files = argv or sorted(p for p in known if p.endswith(".md"))
    dead = check(files, known)
    for d in dead:
        print(d)
    print(f"{len(files)} Markdown files, {len(dead)} dead links", file=sys.stderr)
    return 1 if dead else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
