#!/usr/bin/env python3
"""pixels.py - what the report's picture tests need, with the standard
library only (zlib and struct for PNG, xml.etree for SVG):

  pixels.py near PNG RRGGBB RADIUS TOL X,Y ...
      each point has a pixel within RADIUS whose channels are within TOL
      of the colour; prints the misses, exits 1 on any
  pixels.py blank PNG
      exits 1 when the image has a single colour
  pixels.py project W H FOV TX,TY,TZ DIST YAW PITCH  < x,y,z lines
      screen points of world points under the player's camera
      (src/report/player.js): one "X,Y" line per input line
  pixels.py svgmap SVG PANEL  < frame,value lines
      pixel points of (frame, value) under the axis mapping of panel PANEL
      (an index, or the panel's title): the data-* attributes of its
      <g class="panel">
"""
import math
import struct
import sys
import xml.etree.ElementTree as ET
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(path + ": not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                raise SystemExit(path + ": only 8-bit RGB/RGBA, not interlaced")
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, p = [], bytearray(stride), 0
    for _ in range(h):
        ft = raw[p]
        line = bytearray(raw[p + 1:p + 1 + stride])
        p += 1 + stride
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if ft == 1:
                line[i] = (line[i] + a) & 255
            elif ft == 2:
                line[i] = (line[i] + b) & 255
            elif ft == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ft == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows


def pixel(img, x, y):
    w, h, bpp, rows = img
    r = rows[y]
    px = r[x * bpp:x * bpp + 3]
    if bpp == 4:  # composite on white
        a = r[x * bpp + 3] / 255.0
        px = [round(v * a + 255 * (1 - a)) for v in px]
    return tuple(px)


def near(args):
    img = read_png(args[0])
    want = tuple(int(args[1][i:i + 2], 16) for i in (0, 2, 4))
    radius, tol = float(args[2]), int(args[3])
    misses = 0
    for pt in args[4:]:
        x, y = (float(v) for v in pt.split(","))
        found = False
        r = int(math.ceil(radius))
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                if dx * dx + dy * dy > radius * radius:
                    continue
                xi, yi = int(round(x)) + dx, int(round(y)) + dy
                if 0 <= xi < img[0] and 0 <= yi < img[1]:
                    if all(abs(a - b) <= tol for a, b in zip(pixel(img, xi, yi), want)):
                        found = True
        if not found:
            misses += 1
            xi = min(max(int(round(x)), 0), img[0] - 1)
            yi = min(max(int(round(y)), 0), img[1] - 1)
            print("miss: no #%s within %g px of %s (there: #%02x%02x%02x)"
                  % (args[1], radius, pt, *pixel(img, xi, yi)))
    return 1 if misses else 0


def blank(args):
    img = read_png(args[0])
    first = pixel(img, 0, 0)
    for y in range(0, img[1], 3):
        for x in range(0, img[0], 3):
            if pixel(img, x, y) != first:
                return 0
    print("blank: every pixel is #%02x%02x%02x" % first)
    return 1


def project(args):
    W, H, fov = float(args[0]), float(args[1]), float(args[2])
    t = [float(v) for v in args[3].split(",")]
    dist, yaw, pitch = float(args[4]), math.radians(float(args[5])), math.radians(float(args[6]))
    eye = [t[0] + dist * math.cos(pitch) * math.sin(yaw), t[1] + dist * math.sin(pitch),
           t[2] + dist * math.cos(pitch) * math.cos(yaw)]
    fw = [t[i] - eye[i] for i in range(3)]
    n = math.sqrt(sum(v * v for v in fw))
    fw = [v / n for v in fw]
    rt = [fw[1] * 0 - fw[2] * 1, fw[2] * 0 - fw[0] * 0, fw[0] * 1 - fw[1] * 0]
    n = math.sqrt(sum(v * v for v in rt))
    rt = [v / n for v in rt]
    up = [rt[1] * fw[2] - rt[2] * fw[1], rt[2] * fw[0] - rt[0] * fw[2], rt[0] * fw[1] - rt[1] * fw[0]]
    F = (H / 2) / math.tan(math.radians(fov) / 2)
    for line in sys.stdin:
        if not line.strip():
            continue
        p = [float(v) for v in line.split(",")]
        d = [p[i] - eye[i] for i in range(3)]
        zc = sum(d[i] * fw[i] for i in range(3))
        xc = sum(d[i] * rt[i] for i in range(3))
        yc = sum(d[i] * up[i] for i in range(3))
        print("%.3f,%.3f" % (W / 2 + F * xc / zc, H / 2 - F * yc / zc))
    return 0


def svgmap(args):
    root = ET.parse(args[0]).getroot()
    panels = [g for g in root.iter("{http://www.w3.org/2000/svg}g") if g.get("class") == "panel"]
    if args[1].isdigit():
        g = panels[int(args[1])]
    else:  # the panel whose title is args[1]
        found = [p for p in panels
                 if any(t.text == args[1] for t in p.iter("{http://www.w3.org/2000/svg}text"))]
        if len(found) != 1:
            raise SystemExit("%s: %d panels titled '%s'" % (args[0], len(found), args[1]))
        g = found[0]
    m = {k: float(g.get("data-" + k)) for k in ("f0", "f1", "x0", "x1", "v0", "v1", "y0", "y1")}
    for line in sys.stdin:
        if not line.strip():
            continue
        f, v = (float(s) for s in line.split(","))
        x = m["x0"] + (f - m["f0"]) / (m["f1"] - m["f0"]) * (m["x1"] - m["x0"])
        y = m["y0"] + (v - m["v0"]) / (m["v1"] - m["v0"]) * (m["y1"] - m["y0"])
        print("%.3f,%.3f" % (x, y))
    return 0


if __name__ == "__main__":
    cmds = {"near": near, "blank": blank, "project": project, "svgmap": svgmap}
    if len(sys.argv) < 2 or sys.argv[1] not in cmds:
        raise SystemExit(__doc__)
    sys.exit(cmds[sys.argv[1]](sys.argv[2:]))
