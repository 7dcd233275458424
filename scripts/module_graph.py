#!/usr/bin/env python3
"""The imports between the top-level modules of a crate (src/X.rs or src/X/), tests included;
exits 1 with the modules of any circle among them.

    python3 scripts/module_graph.py crates/srnpb-core/src
"""
import os
import re
import sys


def edges(root):
    graph = {}
    for dirpath, _, files in os.walk(root):
        for f in files:
            if not f.endswith(".rs"):
                continue
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, root).split(os.sep)
            module = rel[0][:-3] if len(rel) == 1 else rel[0]
            if module in ("lib", "main"):
                continue
            # Comments name modules in doc links, which are no imports.
            code = "\n".join(line.split("//")[0] for line in open(path).read().splitlines())
            deps = set(re.findall(r"\bcrate::([a-z_][a-z0-9_]*)", code))
            for group in re.findall(r"\bcrate::\{([^}]*)\}", code):
                deps |= set(re.findall(r"(?:^|,)\s*([a-z_][a-z0-9_]*)", group))
            graph.setdefault(module, set()).update(deps - {module})
    return graph


def circles(graph):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in list(graph):
        if v not in index:
            visit(v)
    return found


graph = edges(sys.argv[1] if len(sys.argv) > 1 else "crates/srnpb-core/src")
for module in sorted(graph):
    print(f"{module:16} -> {' '.join(sorted(graph[module]))}")
found = circles(graph)
if found:
    print("circles:", found)
    sys.exit(1)
print(f"no circle among {len(graph)} top-level modules")
