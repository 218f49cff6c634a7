# positions.py - run inside Blender: `blender -b --python positions.py -- OUTDIR IN.bvh NAME ...`
#
# For every IN.bvh: imports it with Blender's own BVH importer (axis_up='Y',
# which maps BVH (x, y, z) to Blender (x, -z, y); rotations as quaternions,
# since Blender's float32 Euler conversion in each bone's rest frame loses
# digits near gimbal lock), writes every bone's world head (the joint) and,
# for a bone without children, its tail (the End Site) on every frame to
# OUTDIR/NAME.blender.csv in BVH coordinates, then exports the armature with
# Blender's own BVH exporter to OUTDIR/NAME.export.bvh (in Blender's
# coordinates: the importer applied the axis change to the data) and
# imports that too, its positions in OUTDIR/NAME.export.blender.csv.
# A job whose IN.bvh is "armature:" is an armature built in Blender itself
# (armature.py): its positions come from Blender's pose, its BVH from
# Blender's exporter, which is then imported like the others.
# All clips go through one Blender process: its start-up is the slow part.
import builtins
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import armature  # noqa: E402

# Blender 3.4.1's importer opens the file with mode 'rU', which Python 3.11
# refuses; the 'U' (universal newlines) is the default anyway.
_open = builtins.open


def _open_without_u(file, mode='r', *args, **kwargs):
    return _open(file, mode.replace('U', ''), *args, **kwargs)


builtins.open = _open_without_u

argv = sys.argv[sys.argv.index('--') + 1:]
outdir, jobs = argv[0], argv[1:]


def bvh_coords(v):
    # Blender (X, Y, Z) = BVH (x, -z, y)
    return (v[0], v[2], -v[1])


def import_and_write(path, csv_path, axis_up):
    """Imports path; writes positions in the file's own coordinates."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # A Y-up file maps BVH (x, y, z) to Blender (x, -z, y); a Z-up one (what
    # Blender's exporter writes) maps to itself.
    forward = '-Z' if axis_up == 'Y' else 'Y'
    bpy.ops.import_anim.bvh(filepath=path, axis_forward=forward, axis_up=axis_up,
                            rotate_mode='QUATERNION', update_scene_duration=True)
    arm = next(o for o in bpy.context.scene.objects if o.type == 'ARMATURE')
    with _open(path) as f:
        frames = next(int(l.split()[1]) for l in f if l.strip().lower().startswith('frames:'))
    first, last = 1, frames
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = first, last
    back = bvh_coords if axis_up == 'Y' else tuple
    with _open(csv_path, 'w') as out:
        out.write('frame,bone,parent,hx,hy,hz,leaf,tx,ty,tz\n')
        for f in range(first, last + 1):
            scene.frame_set(f)
            for pb in arm.pose.bones:
                h = back(arm.matrix_world @ pb.head)
                t = back(arm.matrix_world @ pb.tail)
                leaf = 0 if pb.children else 1
                out.write('%d,%s,%s,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g\n' % (
                    f - first + 1, pb.name, pb.parent.name if pb.parent else '', *h, leaf, *t))
    return arm, first, last


for i in range(0, len(jobs), 2):
    path, name = jobs[i], jobs[i + 1]
    if path == 'armature:':
        exported = armature.build(outdir, name)
        import_and_write(exported, os.path.join(outdir, name + '.export.blender.csv'), 'Z')
        print('positions.py: %s: built in Blender, frames 1-%d, %d bones' % (
            name, armature.FRAMES, len(armature.BONES)))
        continue
    arm, first, last = import_and_write(path, os.path.join(outdir, name + '.blender.csv'), 'Y')
    bpy.ops.object.select_all(action='DESELECT')
    arm.select_set(True)
    bpy.context.view_layer.objects.active = arm
    exported = os.path.join(outdir, name + '.export.bvh')
    bpy.ops.export_anim.bvh(filepath=exported, frame_start=first, frame_end=last,
                            rotate_mode='NATIVE')
    bones = len(arm.pose.bones)
    import_and_write(exported, os.path.join(outdir, name + '.export.blender.csv'), 'Z')
    print('positions.py: %s: frames %d-%d, %d bones' % (name, first, last, bones))
