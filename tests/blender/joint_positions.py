# Blender's own importers read choreo's files: `blender -b --factory-startup --python
# tests/blender/joint_positions.py -- FILE.glb|FILE.bvh REF.json` imports FILE with Blender's
# glTF or BVH importer, steps its animation frame by frame and prints the largest distance (mm)
# between a bone head Blender computes and choreo's positions for that joint (REF.json:
# `choreo export TAKE REF.json [--rig R]`). Run by tests/blender/blender_check.sh.
import builtins
import json
import math
import sys

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index('--') + 1:]
path, ref_path = args[0], args[1]
ref = json.load(open(ref_path))
to_m = {'mm': 0.001, 'cm': 0.01, 'm': 1.0}.get(ref.get('unit'), 1.0)
fps = ref['fps']
scene = bpy.context.scene
scene.render.fps = round(fps)
scene.render.fps_base = round(fps) / fps

if path.lower().endswith('.bvh'):
    # Debian 12's Blender 3.4 opens BVH files with mode 'rU', which Python 3.11 removed.
    real_open = builtins.open
    builtins.open = lambda f, mode='r', *a, **k: real_open(f, mode.replace('U', ''), *a, **k)
    try:
        bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, frame_start=0, use_fps_scale=False,
                                update_scene_fps=False, rotate_mode='NATIVE')
    finally:
        builtins.open = real_open
    unit = to_m  # a BVH keeps the take's unit; choreo's reference is in it too
else:
    # Debian 12's Blender 3.4 glTF importer uses numpy.bool, which numpy 1.24 removed.
    import numpy
    if not hasattr(numpy, 'bool') or numpy.bool is not bool:
        numpy.bool = bool
    bpy.ops.import_scene.gltf(filepath=path)
    unit = 1.0   # glTF is metres

arm = next(o for o in scene.objects if o.type == 'ARMATURE')
names = ref['names']
up = ref.get('up', 'y')


def reference(f, p):
    x, y, z = ref['frames'][f][p * 3:p * 3 + 3]
    s = to_m / unit
    # Blender is Z up: both importers turn a Y-up file's (x, y, z) into (x, -z, y).
    if up == 'z':
        return Vector((x * s, y * s, z * s))
    return Vector((x * s, -z * s, y * s))


bones = {}
for p, n in enumerate(names):
    b = arm.pose.bones.get(n)
    if b is not None and not n.rstrip('0123456789').endswith('_end'):
        bones[p] = b
frames = len(ref['frames'])
step = max(1, frames // 100)
worst, where = 0.0, ''
# Blender's BVH importer keys the first frame at 1 whatever frame_start says; glTF's at 0.
first = 1 if path.lower().endswith('.bvh') else 0
for f in range(0, frames, step):
    scene.frame_set(first + f)
    for p, b in bones.items():
        head = arm.matrix_world @ b.head
        e = (head - reference(f, p)).length * unit * 1000.0
        if e > worst:
            worst, where = e, '%s at frame %d' % (names[p], f)
print('CHOREO_BLENDER joints=%d of %d worst_mm=%.4f at %s' % (len(bones), len(names), worst, where))
