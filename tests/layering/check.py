#!/usr/bin/env python3
"""The layering check (docs/layers.md): every #include and target_link_libraries of a room
must name itself or a room the table lets it use, and the pure rooms include no threads, no
DDS and call no wall clock. Prints each violation as FILE:LINE: message and exits 1 when there
is any, 0 otherwise.

    check.py [ROOT]      ROOT: the source tree (default: two folders up from this file)
"""
import os
import re
import sys

PURE = ("core", "sim", "planner")
PURE_HEADERS = ("thread", "mutex", "condition_variable", "shared_mutex", "future")
WALL_CLOCK = re.compile(r"\b(system_clock|high_resolution_clock|clock_gettime|gettimeofday|"
                        r"CLOCK_REALTIME|sleep_for|sleep_until|clock_nanosleep)\b")
# The simulation clock is the one place in a pure room that reads the wall clock.
WALL_CLOCK_ALLOWED = ("sim/include/mader_sim/clock.hpp",)
DDS_ROOMS = ("dds",)
SOURCE = (".cpp", ".hpp", ".h", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')


def read(path, **kw):
    with open(path, **kw) as f:
        return f.read()


def read_table(root):
    """The rooms of docs/layers.md: name -> dict(folders, prefixes, libraries, uses)."""
    rooms = {}
    text = read(os.path.join(root, "docs", "layers.md"))
    body = text.split("<!-- rooms:", 1)[1].split("\n\n", 1)[0]
    for line in body.splitlines()[3:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5:
            continue
        name, folders, headers, libraries, uses = cells
        ticks = lambda s: re.findall(r"`([^`]+)`", s)
        rooms[name] = {
            "folders": ticks(folders),
            "prefixes": [h for h in ticks(headers) if h.endswith("/") and "include" not in h],
            "libraries": ticks(libraries),
            "uses": {u.strip() for u in uses.split(",") if u.strip()},
        }
    if not rooms:
        raise SystemExit("docs/layers.md: no rooms table found")
    return rooms


def room_of_file(rel, rooms):
    best, best_len = None, -1
    for name, r in rooms.items():
        for f in r["folders"]:
            if rel.startswith(f) and len(f) > best_len and "/node/" not in rel:
                best, best_len = name, len(f)
    return best


def core_headers(root):
    d = os.path.join(root, "core", "include", "mader")
    return set(os.listdir(d)) if os.path.isdir(d) else set()


def room_of_include(path, rooms, core):
    """The room a quoted include names, or None (a local or external header)."""
    if path.startswith("mader/"):
        return "core" if path[len("mader/"):] in core else "planner"
    for name, r in rooms.items():
        for p in r["prefixes"]:
            if p != "mader/" and path.startswith(p):
                return name
    return None


def check_sources(root, rooms, out):
    core = core_headers(root)
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        if rel_dir == ".":
            dirnames[:] = [d for d in dirnames if not d.startswith(".") and not d.startswith("build")]
        for fn in sorted(filenames):
            if not fn.endswith(SOURCE):
                continue
            rel = os.path.normpath(os.path.join(rel_dir, fn))
            room = room_of_file(rel, rooms)
            if room is None:
                continue  # processes, tests, tools: they may use every room
            allowed = rooms[room]["uses"] | {room}
            text = read(os.path.join(dirpath, fn), errors="replace")
            for n, line in enumerate(text.splitlines(), 1):
                m = INCLUDE.match(line)
                if m:
                    kind, path = m.groups()
                    where = "%s:%d" % (rel, n)
                    target = room_of_include(path, rooms, core) if kind == '"' else None
                    if target is not None and target not in allowed:
                        out.append("%s: room %s includes %s (room %s), which docs/layers.md does "
                                   "not let it use" % (where, room, path, target))
                    dds = path.startswith("dds/") or path == "mader_msgs.h"
                    if dds and room not in DDS_ROOMS:
                        out.append("%s: room %s includes %s (DDS)" % (where, room, path))
                    if room in PURE and kind == "<" and path in PURE_HEADERS:
                        out.append("%s: pure room %s includes <%s>" % (where, room, path))
                if room in PURE and rel not in WALL_CLOCK_ALLOWED:
                    code = line.split("//", 1)[0]
                    w = WALL_CLOCK.search(code)
                    if w:
                        out.append("%s:%d: pure room %s uses %s (a wall clock or a sleep)"
                                   % (rel, n, room, w.group(1)))


def cmake_commands(text, name):
    """(line, [arguments]) of every call of `name` in a CMakeLists.txt."""
    text = re.sub(r"#[^\n]*", "", text)
    for m in re.finditer(r"\b%s\s*\(([^)]*)\)" % name, text):
        yield text.count("\n", 0, m.start()) + 1, m.group(1).split()


def check_links(root, rooms, out):
    room_of_library = {lib: name for name, r in rooms.items() for lib in r["libraries"]}
    for dirpath, dirnames, filenames in os.walk(root):
        rel_dir = os.path.relpath(dirpath, root)
        if rel_dir == ".":
            dirnames[:] = [d for d in dirnames if not d.startswith(".") and not d.startswith("build")]
        if "CMakeLists.txt" not in filenames:
            continue
        rel = os.path.normpath(os.path.join(rel_dir, "CMakeLists.txt"))
        text = read(os.path.join(dirpath, "CMakeLists.txt"))
        for line, args in cmake_commands(text, "target_link_libraries"):
            if not args or args[0] not in room_of_library:
                continue  # executables and tests may link every room
            room = room_of_library[args[0]]
            allowed = rooms[room]["uses"] | {room}
            for lib in args[1:]:
                target = room_of_library.get(lib)
                if target is not None and target not in allowed:
                    out.append("%s:%d: %s (room %s) links %s (room %s), which docs/layers.md "
                               "does not let it use" % (rel, line, args[0], room, lib, target))
                if lib.startswith("CycloneDDS::") and room not in DDS_ROOMS:
                    out.append("%s:%d: %s (room %s) links %s (DDS)" % (rel, line, args[0], room, lib))


def check(root):
    rooms = read_table(root)
    for name, r in rooms.items():
        unknown = r["uses"] - set(rooms)
        if unknown:
            raise SystemExit("docs/layers.md: room %s uses unknown rooms %s" % (name, sorted(unknown)))
    out = []
    check_sources(root, rooms, out)
    check_links(root, rooms, out)
    return out


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    problems = check(os.path.abspath(root))
    for p in problems:
        print(p)
    if problems:
        print("%d layering violation(s) (docs/layers.md)" % len(problems))
        return 1
    print("layering: every include and link is one docs/layers.md allows")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
