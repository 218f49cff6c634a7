# compare.py - Blender's joint positions against amcik's.
#
#   python3 compare.py BLENDER.csv SKEL.asf FK.csv bvh|blender|zup [BOUND [LABEL]]
#
# BLENDER.csv is positions.py's (BVH coordinates).  amcik's positions are
# `amcik fk` of SKEL.asf: the joint of bone J sits at J's start, which is the
# end of J's parent in the ASF hierarchy (the root's: its own end), and a
# leaf's End Site at J's end.  FK.csv is in BVH coordinates ("bvh") or in
# Blender's ("blender": a BVH that Blender exported), or both are in
# Blender's Z-up coordinates ("zup": Blender reading its own export, or an
# armature built in Blender).  Blender's root bone is the ASF's 'root'
# whatever its BVH name, unless the BVH has a root above it.  Frames match by position.  Prints
# the worst distance in units of the skeleton's height (the largest vertical
# extent of the joints over the clip) and fails above BOUND (default 1e-6).
import csv
import sys

blender_csv, asf, fk_csv, coords = sys.argv[1:5]
bound = float(sys.argv[5]) if len(sys.argv) > 5 else 1e-6

parent = {}
with open(asf) as f:
    lines = [l.split() for l in f.read().splitlines()]
i = next(k for k, l in enumerate(lines) if l and l[0] == ':hierarchy')
for l in lines[i + 2:]:
    if l and l[0] == 'end':
        break
    for child in l[1:]:
        parent[child] = l[0]

fk = {}
frames = []
with open(fk_csv) as f:
    for r in csv.DictReader(f):
        v = (float(r['x']), float(r['y']), float(r['z']))
        if coords == 'blender':
            v = (v[0], v[2], -v[1])
        if not frames or frames[-1] != r['frame']:
            frames.append(r['frame'])
        fk[(len(frames), r['bone'])] = v

worst, where, n = 0.0, '', 0
ymin, ymax = float('inf'), float('-inf')
with open(blender_csv) as f:
    for r in csv.DictReader(f):
        fr = int(r['frame'])
        # A bone without parent in Blender is the ASF's root, unless the BVH
        # had a root of its own above it (Blender's exporter writes "__0"
        # above several root bones).
        bone = r['bone'] if r['parent'] or r['bone'] in parent else 'root'
        joint = fk[(fr, parent.get(bone, bone))] if bone != 'root' else fk[(fr, 'root')]
        checks = [((float(r['hx']), float(r['hy']), float(r['hz'])), joint, 'head')]
        if r['leaf'] == '1':
            checks.append(((float(r['tx']), float(r['ty']), float(r['tz'])), fk[(fr, bone)], 'tail'))
        for b, a, what in checks:
            d = sum((x - y) ** 2 for x, y in zip(a, b)) ** 0.5
            up = a[2] if coords == 'zup' else a[1]
            ymin, ymax = min(ymin, up), max(ymax, up)
            n += 1
            if d > worst:
                worst, where = d, 'frame %d %s %s' % (fr, r['bone'], what)
height = ymax - ymin
label = sys.argv[6] if len(sys.argv) > 6 else blender_csv.rsplit('/', 1)[-1]
print('%s: %d positions, worst %.3g of the height %.6g (%s)' % (
    label, n, worst / height, height, where))
sys.exit(0 if n > 0 and worst <= bound * height else 1)
