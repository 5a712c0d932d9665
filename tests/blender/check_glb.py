# Blender as a client of hypoface's glTF files: imports a .glb with Blender's own importer and prints, as one JSON
# line, the shape keys of each mesh, the actions and their frame ranges, and the scene's size in Blender units
# (metres). Usage: blender -b --factory-startup --python tests/blender/check_glb.py -- FILE.glb
import json
import sys

import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool  # Debian 12's Blender 3.4 importer with numpy 1.24

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
meshes = {}
lo = [float("inf")] * 3
hi = [float("-inf")] * 3
for obj in bpy.context.scene.objects:
    if obj.type != "MESH":
        continue
    keys = obj.data.shape_keys
    meshes[obj.name] = [k.name for k in keys.key_blocks][1:] if keys else []
    for corner in obj.bound_box:
        w = obj.matrix_world @ __import__("mathutils").Vector(corner)
        for i in range(3):
            lo[i] = min(lo[i], w[i])
            hi[i] = max(hi[i], w[i])
actions = {a.name: [a.frame_range[0], a.frame_range[1], len(a.fcurves)] for a in bpy.data.actions}
print("HYPOFACE " + json.dumps({
    "file": path,
    "meshes": meshes,
    "actions": actions,
    "fps": bpy.context.scene.render.fps,
    "size": [hi[i] - lo[i] for i in range(3)],
}))
