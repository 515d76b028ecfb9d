# blender_import.py — Blender's own glTF importer on a file mflm exported:
#   blender -b --factory-startup --python tests/cli/blender_import.py -- FILE.glb
# Prints "BLENDER_IMPORT <meshes> <vertices> <cameras> <colour attributes>" once imported.
import sys

import bpy

bpy.ops.wm.read_factory_settings(use_empty=True)
path = sys.argv[sys.argv.index("--") + 1]
# Debian's Blender 3.4 with its numpy 1.24 fails the default shading guess ('NORMALS' uses np.bool,
# gone from numpy) on any file; 'SMOOTH' takes the importer's other path
bpy.ops.import_scene.gltf(filepath=path, import_shading='SMOOTH')
meshes = [o for o in bpy.data.objects if o.type == 'MESH']
cameras = [o for o in bpy.data.objects if o.type == 'CAMERA']
vertices = sum(len(o.data.vertices) for o in meshes)
colours = sorted({c.name for o in meshes for c in o.data.color_attributes})
print("BLENDER_IMPORT", len(meshes), vertices, len(cameras), ",".join(colours) or "-")
