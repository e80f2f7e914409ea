#!/usr/bin/env python3
"""The house's rules, measured (docs/architecture.md).

Reads every C++ file of the libraries and reports:
  1. includes across rooms that the room table below does not allow (a room includes only rooms
     below it);
  2. includes running back up inside a library: cycles in the graph of its modules (a module is
     a header with its source, foo.hpp + foo.cpp), each an arrow from a lower file to a higher one;
  3. source files over 450 lines (tests, benchmarks and tools included).
Exits 1 when any is found, 0 otherwise.  Usage: scripts/architecture.py [ROOT]
"""
import collections
import os
import re
import sys

# room -> (folder, the rooms it may include). Lower rooms first.
ROOMS = {
    "core": ("core", []),
    "io": ("io", ["core"]),
    "models": ("models", ["core", "io"]),
    "identify": ("identify", ["core", "io", "models"]),
    "identify_testing": ("identify/testing", ["core", "io", "models", "identify"]),
    "tune": ("tune", ["core", "io"]),
    "thesis": ("thesis", ["core", "io", "tune"]),
    "export": ("export", ["core", "io", "tune"]),
    "sweep": ("sweep", ["core", "io", "tune"]),
    "cli": ("cli", ["core", "io", "models", "identify", "tune", "thesis", "export", "sweep"]),
}
# Folders whose files may include any library room (not libraries themselves).
USERS = ["bench", "tests", "python"]
MAX_LINES = 450
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def room_of(path):
    best = None
    for room, (folder, _) in ROOMS.items():
        if path == folder or path.startswith(folder + "/"):
            if best is None or len(folder) > len(ROOMS[best][0]):
                best = room
    return best


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
    files = []
    for folder in [f for f, _ in ROOMS.values()] + USERS:
        for dirpath, dirnames, names in os.walk(os.path.join(root, folder)):
            dirnames[:] = [d for d in dirnames if not d.startswith("build")]
            files += [os.path.relpath(os.path.join(dirpath, n), root)
                      for n in names if n.endswith((".cpp", ".hpp", ".h"))]
    files = sorted(set(files))
    public = {}  # "pzt/x/y.hpp" -> path
    for f in files:
        m = re.search(r"/include/(pzt/.*)$", f)
        if m:
            public[m.group(1)] = f

    def resolve(f, target):
        if target in public:
            return public[target]
        local = os.path.normpath(os.path.join(os.path.dirname(f), target))
        return local if local in files else None

    problems = 0
    edges = collections.defaultdict(set)
    for f in files:
        room = room_of(f)
        with open(os.path.join(root, f), encoding="utf-8", errors="replace") as text:
            lines = text.readlines()
        if len(lines) > MAX_LINES:
            print(f"long file: {f}: {len(lines)} lines (at most {MAX_LINES})")
            problems += 1
        for number, line in enumerate(lines, 1):
            m = INCLUDE.match(line)
            target = resolve(f, m.group(1)) if m else None
            if target is None:
                continue
            to = room_of(target)
            if room is None:  # a user of the libraries: it may include any room but cli's
                continue
            if to != room and to not in ROOMS[room][1]:
                print(f"room: {f}:{number}: {room} includes {to} ({m.group(1)})")
                problems += 1
            elif to == room:
                module = lambda p: os.path.splitext(os.path.basename(p))[0]
                if module(f) != module(target):
                    edges[(room, module(f))].add(((room, module(target)), f"{f}:{number}"))

    # Strongly connected components of each library's module graph (Tarjan).
    index, low, stack, on_stack, counter = {}, {}, [], set(), [0]
    sys.setrecursionlimit(100000)

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w, _ in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                report(component)

    def report(component):
        nonlocal problems
        names = ", ".join(sorted(m for _, m in component))
        arrows = [where for v in component for w, where in edges[v] if w in component]
        print(f"cycle in {next(iter(component))[0]}: {names} ({len(arrows)} includes: "
              + "; ".join(sorted(arrows)) + ")")
        problems += 1  # at least one of its arrows runs back up

    nodes = set(edges) | {w for targets in edges.values() for w, _ in targets}
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    print(f"{len(files)} files; {problems} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
