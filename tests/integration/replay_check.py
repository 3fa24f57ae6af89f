#!/usr/bin/env python3
"""Checks a screenshot and the DOM of the replay page (tests/integration/replay_browser.sh).

  replay_check.py DOM.html SHOT.png POSITIONS.txt T [T_OTHER]

POSITIONS.txt: lines "agent ID T x y z" (where the agents are, independently of the page).
Checks: the page finished its script (body data-ready), the element #errors is empty, the time
shown is "t = T s" (2 decimals), and in the PNG (decoded here with zlib, standard library only)
each agent's legend colour fills the pixels around where its position at T projects in the top
view (the page's mapping x_px = left + ox + scale x, y_px = top + oy - scale y, from canvas#top's
data attributes), and is absent where it was at T_OTHER. The 3-D view is not blank. The
collisions listed and counted are the embedded report's.
Exit 0 when every check passes, 1 otherwise (each failure printed).
"""
import html
import json
import re
import struct
import sys
import zlib


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit non-interlaced RGB or RGBA PNG."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(path + ": not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace != 0:
                raise ValueError("unsupported PNG: depth %d, colour type %d, interlace %d"
                                 % (depth, ctype, interlace))
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    if width is None:
        raise ValueError(path + ": no IHDR")
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        ftype, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if ftype == 1:
                line[x] = (line[x] + a) & 255
            elif ftype == 2:
                line[x] = (line[x] + b) & 255
            elif ftype == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
            elif ftype != 0:
                raise ValueError("bad PNG filter %d" % ftype)
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, bpp)])
        prev = line
    return width, height, rows


def attr(tag, name):
    m = re.search(r'\b%s="([^"]*)"' % re.escape(name), tag)
    if not m:
        raise ValueError("no %s in %s" % (name, tag))
    return m.group(1)


def main(argv):
    if len(argv) not in (5, 6):
        print(__doc__, file=sys.stderr)
        return 2
    dom_path, png_path, pos_path, t_text = argv[1:5]
    t_other = float(argv[5]) if len(argv) == 6 else None
    T = float(t_text)
    failures = []
    dom = open(dom_path, encoding="utf-8").read()

    if not re.search(r'<body[^>]*data-ready="1"', dom):
        failures.append("the page's script did not finish (no data-ready on body)")
    m = re.search(r'<div id="errors">(.*?)</div>', dom, re.S)
    if not m:
        failures.append("no #errors element")
    elif m.group(1).strip():
        failures.append("script errors on the page: " + html.unescape(m.group(1).strip()))
    m = re.search(r'<span id="time"[^>]*>(.*?)</span>', dom)
    want = "t = %.2f s" % T
    if not m or html.unescape(m.group(1)) != want:
        failures.append("time shown %r, expected %r" % (m.group(1) if m else None, want))

    # The page lists what the C++ metrics found: the embedded report's events, one entry each
    # with its time, and its collision count in the headline.
    m = re.search(r'<script id="replay-data" type="application/json">(.*?)</script>', dom, re.S)
    data = json.loads(m.group(1)) if m else None
    if data is None:
        failures.append("no embedded replay data")
    else:
        events = data["report"]["safety"]["events"]
        listed = [float(t) for t in re.findall(r'<div class="jump collision" data-time="([^"]*)"', dom)]
        if len(listed) != len(events) or any(
                abs(a - e["min_ratio_time"]) > 1e-6 for a, e in zip(listed, events)):
            failures.append("collisions listed at %s, the report's at %s"
                            % (listed, [e["min_ratio_time"] for e in events]))
        m = re.search(r'<td id="metric-collision-events">([^<]*)</td>', dom)
        count = data["report"]["safety"]["collision_events"]
        if not m or not m.group(1).startswith("%d " % count):
            failures.append("headline collision events %r, the report's %d"
                            % (m.group(1) if m else None, count))
        print("collisions listed: %d (report: %d events)" % (len(listed), count))

    top = re.search(r'<canvas id="top"[^>]*>', dom).group(0)
    ox, oy, scale = (float(attr(top, k)) for k in ("data-ox", "data-oy", "data-scale"))
    left, top_px, dpr = (float(attr(top, k)) for k in ("data-left", "data-top", "data-dpr"))
    colors = {}
    for tag in re.findall(r'<div class="agent[^"]*"[^>]*>', dom):
        colors[int(attr(tag, "data-id"))] = attr(tag, "data-color")
    positions = {}
    for line in open(pos_path):
        w = line.split()
        if len(w) == 6 and w[0] == "agent":
            positions[(int(w[1]), float(w[2]))] = (float(w[3]), float(w[4]))
    width, height, rows = read_png(png_path)

    def pixel(x, y):
        return (round(dpr * (left + ox + scale * x)), round(dpr * (top_px + oy - scale * y)))

    def share(hexcolor, px, py, r=2, tol=24):
        want = tuple(int(hexcolor[k:k + 2], 16) for k in (1, 3, 5))
        hits = total = 0
        for y in range(py - r, py + r + 1):
            for x in range(px - r, px + r + 1):
                if 0 <= x < width and 0 <= y < height:
                    total += 1
                    hits += max(abs(a - b) for a, b in zip(rows[y][x], want)) <= tol
        return hits, total

    agents = sorted({i for (i, t) in positions if t == T})
    if not agents:
        failures.append("no agent positions at T = %g in %s" % (T, pos_path))
    if sorted(colors) != agents:
        failures.append("legend agents %s, expected %s" % (sorted(colors), agents))
    if len(set(colors.values())) != len(colors):
        failures.append("agents share a colour: %s" % colors)
    for i in agents:
        if i not in colors:
            continue
        x, y = positions[(i, T)]
        px, py = pixel(x, y)
        hits, total = share(colors[i], px, py)
        print("agent %d at (%.3f, %.3f) -> pixel (%d, %d): %d/%d pixels of %s"
              % (i, x, y, px, py, hits, total, colors[i]))
        if hits < 0.8 * total:
            failures.append("agent %d: colour %s at %d/%d pixels around (%d, %d), expected most"
                            % (i, colors[i], hits, total, px, py))
        if t_other is not None and (i, t_other) in positions:
            xo, yo = positions[(i, t_other)]
            qx, qy = pixel(xo, yo)
            hits, total = share(colors[i], qx, qy)
            if hits > 2:
                failures.append("agent %d: its colour is also where it was at t = %g, pixel (%d, %d)"
                                % (i, t_other, qx, qy))

    v3 = re.search(r'<canvas id="view3d"[^>]*>', dom).group(0)
    vl, vt = float(attr(v3, "data-left")), float(attr(v3, "data-top"))
    vw, vh = float(attr(v3, "width")) / dpr, float(attr(v3, "height")) / dpr  # CSS pixels
    drawn = 0
    for y in range(int(dpr * vt), min(height, int(dpr * (vt + vh)))):
        for x in range(int(dpr * vl), min(width, int(dpr * (vl + vw))), 2):
            drawn += rows[y][x] != (255, 255, 255)
    print("3-D view: %d non-white pixels (every other column)" % drawn)
    if drawn < 2000:
        failures.append("the 3-D view is nearly blank (%d non-white pixels)" % drawn)

    for f in failures:
        print("replay_check: FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
