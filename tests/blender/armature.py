# armature.py - a BVH from another source than amcik: an armature built and
# animated in Blender itself, exported with Blender's own BVH exporter.
#
# build(outdir, name) makes an armature of bones in no axis-aligned
# directions, with rolls, connected and unconnected children (Blender
# writes six channels for the unconnected ones), two root bones (Blender
# then writes a dummy root "__0" with no channels) and every Euler rotation
# order, keys rotations and locations on 24 frames, writes every bone's
# world head and, for a bone without children, its tail on every frame to
# OUTDIR/NAME.blender.csv (Blender's coordinates: what amcik must find in
# the export), and exports OUTDIR/NAME.export.bvh with rotate_mode NATIVE
# (each bone's own order).  positions.py then imports the export too.
import math

import bpy

# name, parent, head, tail, roll (degrees), connected, rotation mode
BONES = [
    ('Hips', None, (0.0, 0.1, 1.0), (0.02, 0.12, 1.12), 0, False, 'XYZ'),
    ('Spine', 'Hips', None, (0.03, 0.08, 1.35), 15, True, 'YXZ'),
    ('Chest', 'Spine', None, (0.0, 0.1, 1.55), -10, True, 'ZXY'),
    ('Neck', 'Chest', (0.0, 0.12, 1.6), (0.01, 0.1, 1.7), 5, False, 'ZYX'),
    ('Head', 'Neck', None, (0.0, 0.02, 1.88), 0, True, 'XZY'),
    ('Shoulder.L', 'Chest', (0.04, 0.1, 1.5), (0.18, 0.14, 1.52), 30, False, 'YZX'),
    ('UpperArm.L', 'Shoulder.L', None, (0.45, 0.16, 1.42), -45, True, 'XYZ'),
    ('Forearm.L', 'UpperArm.L', None, (0.7, 0.05, 1.38), 60, True, 'ZXY'),
    ('Thigh.L', 'Hips', (0.1, 0.1, 0.98), (0.12, 0.05, 0.55), 10, False, 'YXZ'),
    ('Shin.L', 'Thigh.L', None, (0.13, 0.12, 0.12), -20, True, 'XZY'),
    ('Foot.L', 'Shin.L', None, (0.15, -0.05, 0.03), 90, True, 'ZYX'),
    ('Prop', None, (0.5, -0.4, 0.2), (0.6, -0.3, 0.5), 25, False, 'YZX'),
]
FRAMES = 24


def build(outdir, name):
    import os
    bpy.ops.wm.read_factory_settings(use_empty=True)
    data = bpy.data.armatures.new(name)
    arm = bpy.data.objects.new(name, data)
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    arm.select_set(True)
    bpy.ops.object.mode_set(mode='EDIT')
    for bname, parent, head, tail, roll, connected, _ in BONES:
        eb = data.edit_bones.new(bname)
        if parent:
            eb.parent = data.edit_bones[parent]
            eb.use_connect = connected
        eb.head = head if head else data.edit_bones[parent].tail
        eb.tail = tail
        eb.roll = math.radians(roll)
    bpy.ops.object.mode_set(mode='POSE')
    for i, (bname, _, _, _, _, connected, mode) in enumerate(BONES):
        pb = arm.pose.bones[bname]
        pb.rotation_mode = mode
        for f in range(1, FRAMES + 1):
            pb.rotation_euler = tuple(0.6 * math.sin(0.23 * f * (1 + 0.1 * k) + i + 1.7 * k)
                                      for k in range(3))
            pb.keyframe_insert('rotation_euler', frame=f)
            if not connected:
                pb.location = tuple(0.05 * math.sin(0.31 * f + i + k) for k in range(3))
                pb.keyframe_insert('location', frame=f)
    bpy.ops.object.mode_set(mode='OBJECT')
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, FRAMES
    with open(os.path.join(outdir, name + '.blender.csv'), 'w') as out:
        out.write('frame,bone,parent,hx,hy,hz,leaf,tx,ty,tz\n')
        for f in range(1, FRAMES + 1):
            scene.frame_set(f)
            for pb in arm.pose.bones:
                h = arm.matrix_world @ pb.head
                t = arm.matrix_world @ pb.tail
                out.write('%d,%s,%s,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g\n' % (
                    f, pb.name, pb.parent.name if pb.parent else '', *h,
                    0 if pb.children else 1, *t))
    exported = os.path.join(outdir, name + '.export.bvh')
    bpy.ops.export_anim.bvh(filepath=exported, frame_start=1, frame_end=FRAMES,
                            rotate_mode='NATIVE')
    return exported
