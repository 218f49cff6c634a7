#!/usr/bin/env python3
"""truth-check.py - an outside check of what amcik wrote, for tests/cli-truth.sh.

Reads the ASF and the written AMC with its own small parser, poses every
frame with its own forward kinematics (../shared/mocap/conventions.md), and
compares the figures amcik printed with what the written file gives:

  truth-check.py stats ASF AMC STATS.csv TOLERANCE NAME=BONE...
      every row's achieved_x/y/z equal to the FK of the written file to its
      printed 10 digits, error_after likewise, every converged row within
      TOLERANCE of its target (give or take the target's printed digits)
  truth-check.py skate ASF AMC CONTACTS.csv SUMMARY.json
      every contact's skate_result (the foot's horizontal drift summed over
      the contact) and the summary's skate and penetration from the file

Prints one line of findings; exits 1 on the first figure that disagrees.
Nothing of amcik is used: only the files.
"""
import csv
import json
import math
import sys


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return [[1, 0, 0], [0, c, -s], [0, s, c]]
    if axis == 1:
        return [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def vec(A, x):
    return [sum(A[i][k] * x[k] for k in range(3)) for i in range(3)]


def transpose(A):
    return [[A[j][i] for j in range(3)] for i in range(3)]


IDENT = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
AXIS = {"x": 0, "y": 1, "z": 2}


def euler(order, angles):
    """The rotations of the order token, first applied first, about fixed axes:
    "XYZ" is Rz(a3) Ry(a2) Rx(a1), each angle belonging to its axis."""
    R = IDENT
    for ch in order.lower():
        R = mul(rot(AXIS[ch], angles[AXIS[ch]]), R)
    return R


def parse_asf(path):
    sk = {"rad": False, "bones": {}, "order": [], "root_order": [], "root_axis": "XYZ",
          "position": [0, 0, 0], "orientation": [0, 0, 0], "children": {}}
    section, bone = None, None
    for raw in open(path, encoding="latin-1"):
        line = raw.split("#")[0].strip()
        if not line:
            continue
        t = line.replace("(", " ").replace(")", " ").replace(",", " ").split()
        if t[0].startswith(":"):
            section = t[0]
            continue
        if section == ":units" and t[0] == "angle":
            sk["rad"] = t[1].lower().startswith("rad")
        elif section == ":root":
            if t[0] == "order":
                sk["root_order"] = [x.lower() for x in t[1:]]
            elif t[0] == "axis":
                sk["root_axis"] = t[1]
            elif t[0] == "position":
                sk["position"] = [float(x) for x in t[1:4]]
            elif t[0] == "orientation":
                sk["orientation"] = [float(x) for x in t[1:4]]
        elif section == ":bonedata":
            if t[0] == "begin":
                bone = {"dof": [], "axis": [0, 0, 0], "order": "XYZ", "direction": [0, 0, 0], "length": 0}
            elif t[0] == "end":
                sk["bones"][bone["name"]] = bone
                sk["order"].append(bone["name"])
            elif t[0] == "name":
                bone["name"] = t[1]
            elif t[0] == "direction":
                bone["direction"] = [float(x) for x in t[1:4]]
            elif t[0] == "length":
                bone["length"] = float(t[1])
            elif t[0] == "axis":
                bone["axis"] = [float(x) for x in t[1:4]]
                bone["order"] = t[4]
            elif t[0] == "dof":
                bone["dof"] = [x.lower() for x in t[1:]]
        elif section == ":hierarchy":
            if t[0] not in ("begin", "end"):
                sk["children"].setdefault(t[0], []).extend(t[1:])
    return sk


def parse_amc(path):
    frames, cur = [], None
    for raw in open(path, encoding="latin-1"):
        line = raw.strip()
        if not line or line.startswith("#") or line.startswith(":"):
            continue
        t = line.split()
        if t[0].isdigit() and len(t) == 1:
            cur = {}
            frames.append((int(t[0]), cur))
        else:
            cur[t[0]] = [float(x) for x in t[1:]]
    return frames


def rotation(dof, values, scale):
    """M of a bone's channels, applied in the listed order."""
    M = IDENT
    for name, v in zip(dof, values):
        if name in ("rx", "ry", "rz"):
            M = mul(rot(AXIS[name[1]], v * scale), M)
    return M


def fk(sk, channels):
    scale = 1.0 if sk["rad"] else math.pi / 180
    d2r = scale
    C0 = euler(sk["root_axis"], [a * d2r for a in sk["orientation"]])
    rv = channels.get("root", [0] * len(sk["root_order"]))
    M0 = rotation(sk["root_order"], rv, scale)
    t = [0.0, 0.0, 0.0]
    for name, v in zip(sk["root_order"], rv):
        if name in ("tx", "ty", "tz"):
            t[AXIS[name[1]]] = v
    G = {"root": mul(mul(C0, M0), transpose(C0))}
    end = {"root": [t[k] + sk["position"][k] for k in range(3)]}
    todo = ["root"]
    while todo:
        p = todo.pop()
        for b in sk["children"].get(p, []):
            bone = sk["bones"][b]
            C = euler(bone["order"], [a * d2r for a in bone["axis"]])
            M = rotation(bone["dof"], channels.get(b, []), scale)
            G[b] = mul(mul(mul(G[p], C), M), transpose(C))
            d = bone["direction"]
            n = math.sqrt(sum(x * x for x in d))
            off = vec(G[b], [bone["length"] * x / n for x in d])
            end[b] = [end[p][k] + off[k] for k in range(3)]
            todo.append(b)
    return end


def printed_ok(printed, exact):
    """printed ("%.10g") stands for exact: within half a unit of its tenth digit,
    plus what two FK implementations may differ by."""
    if exact == 0:
        return abs(printed) < 1e-12
    unit = 10 ** (math.floor(math.log10(abs(exact))) - 9)
    return abs(printed - exact) <= 0.5 * unit * (1 + 1e-6) + 1e-12 * (1 + abs(exact))


def fail(msg):
    print("truth-check: " + msg)
    sys.exit(1)


def check_stats(asf, amc, stats, tol, pairs):
    sk = parse_asf(asf)
    frames = dict(parse_amc(amc))
    bone_of = dict(p.split("=", 1) for p in pairs)
    posed, rows, converged, worst = {}, 0, 0, 0.0
    with open(stats, newline="") as fp:
        reader = csv.reader(fp)
        header = next(reader)
        # The 14 normative columns, then the two orientation columns appended.
        if len(header) != 16 or header[13] != "max_delta_deg":
            fail("header has %d columns" % len(header))
        for r in reader:
            if len(r) != 16:
                fail("row %r has %d columns" % (r, len(r)))
            num, name = int(r[0]), r[1]
            if num not in posed:
                posed = {num: fk(sk, frames[num])}
            p = posed[num][bone_of[name]]
            target = [float(x) for x in r[2:5]]
            for k in range(3):
                if not printed_ok(float(r[5 + k]), p[k]):
                    fail("frame %d %s: achieved %s printed, %.17g in the written file" % (num, name, r[5 + k], p[k]))
            err = math.sqrt(sum((target[k] - p[k]) ** 2 for k in range(3)))
            slack = 1e-9 * (1 + max(abs(x) for x in target))   # the target's own printed digits
            if abs(float(r[9]) - err) > slack + 1e-9 * err:
                fail("frame %d %s: error_after %s printed, %.10g in the written file" % (num, name, r[9], err))
            if r[11] == "converged":
                converged += 1
                worst = max(worst, err)
                if err > tol + slack:
                    fail("frame %d %s: converged, but %.6g from its target in the written file" % (num, name, err))
            rows += 1
    print("truth-check: %d rows agree with the written file; %d converged, at most %.4g from target"
          % (rows, converged, worst))


def check_skate(asf, amc, contacts, summary):
    sk = parse_asf(asf)
    frames = parse_amc(amc)
    index = {num: i for i, (num, _) in enumerate(frames)}
    ends = [fk(sk, ch) for _, ch in frames]
    total = 0.0
    with open(contacts, newline="") as fp:
        reader = csv.reader(fp)
        next(reader)
        n = 0
        for r in reader:
            foot, first, last = r[0], index[int(r[1])], index[int(r[2])]
            s = sum(math.hypot(ends[f][foot][0] - ends[f - 1][foot][0], ends[f][foot][2] - ends[f - 1][foot][2])
                    for f in range(first + 1, last + 1))
            if not printed_ok(float(r[8]), s) and abs(float(r[8]) - s) > 1e-12:
                fail("contact %s %s-%s: skate_result %s printed, %.10g in the written file" % (foot, r[1], r[2], r[8], s))
            total += s
            n += 1
    doc = json.load(open(summary))
    rt = doc["retarget"]
    said = rt["skate"]["result"]
    if abs(said - total) > 5e-6 * total + 1e-12:
        fail("summary skate %r, %.6g in the written file" % (said, total))
    pen = 0.0
    for ft in rt["feet"]:
        pen = max([pen] + [ft["floor"] - e[ft["foot"]][1] for e in ends])
    if abs(rt["penetration"]["result"] - pen) > 5e-6 * pen + 1e-12:
        fail("summary penetration %r, %.6g in the written file" % (rt["penetration"]["result"], pen))
    print("truth-check: skate %.6g over %d contacts and penetration %.3g agree with the written file"
          % (total, n, pen))


if __name__ == "__main__":
    if len(sys.argv) >= 6 and sys.argv[1] == "stats":
        check_stats(sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), sys.argv[6:])
    elif len(sys.argv) == 6 and sys.argv[1] == "skate":
        check_skate(*sys.argv[2:6])
    else:
        print(__doc__)
        sys.exit(2)
