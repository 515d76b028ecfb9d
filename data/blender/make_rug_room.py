# make_rug_room.py — a room as a modeller leaves it: walls whose normals point out, every material
# double-sided (Blender's default), a rug lying 0.5 mm above the floor, a picture frame 1 mm off a
# wall, a ceiling lamp, and a box sliding across the rug. Exported with Blender's own glTF
# exporter; one frame path-traced with Cycles as the reference (blender_kit.py).
#   blender -b --factory-startup --python data/blender/make_rug_room.py -- OUT_DIR [FRAME [SAMPLES]]
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_kit  # noqa: E402

out_dir, ref_frame, ref_samples = blender_kit.command_line(16, 4096)
scene = blender_kit.new_scene(32, 160, 120)


def material(name, rgb, emission=None, strength=1.0):
    return blender_kit.material(name, rgb, emission, strength, specular=0.0)


def box(name, size, location, mat):
    """A box with Blender's outward normals."""
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=location)
    ob = bpy.context.active_object
    ob.name = name
    ob.scale = size
    bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
    ob.data.materials.append(mat)
    return ob


def plane(name, size, location, rotation, mat):
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=location, rotation=rotation)
    ob = bpy.context.active_object
    ob.name = name
    ob.scale = (*size, 1.0)
    bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
    ob.data.materials.append(mat)
    return ob


wall = material("wall", (0.75, 0.73, 0.7))
rug = material("rug", (0.6, 0.15, 0.1))
frame = material("frame", (0.15, 0.3, 0.6))
wood = material("wood", (0.5, 0.35, 0.2))
light = material("light", (0.8, 0.8, 0.8), emission=(1.0, 0.95, 0.85), strength=12.0)

box("room", (4.0, 4.0, 3.0), (0.0, 0.0, 1.5), wall)  # normals out, as created
plane("rug", (2.0, 1.5), (0.0, 0.3, 0.0005), (0.0, 0.0, 0.0), rug)  # 0.5 mm above the floor
box("frame", (0.8, 0.02, 0.6), (0.4, 1.989, 1.6), frame)  # 1 mm off the back wall (y = 2)
plane("lamp", (0.8, 0.8), (0.0, 0.0, 2.99), (3.14159265, 0.0, 0.0), light)  # facing down
crate = box("crate", (0.5, 0.5, 0.5), (-0.8, 0.0, 0.2505), wood)  # on the rug
crate.keyframe_insert(data_path="location", frame=1)
crate.location = (0.6, 0.5, 0.2505)
crate.keyframe_insert(data_path="location", frame=32)

bpy.ops.object.camera_add(location=(0.0, -1.9, 1.4), rotation=(1.30, 0.0, 0.0))
cam = bpy.context.active_object
cam.name = "camera"
scene.camera = cam

bpy.ops.export_scene.gltf(filepath=f"{out_dir}/blender_rug_room.glb", export_format="GLB",
                          export_cameras=True, export_lights=False, export_apply=True,
                          export_animations=True)
print("exported", out_dir)

# the reference: diffuse shaders, and the double-sided lamp emitting from both sides
blender_kit.diffuse_and_emission_only(one_sided_emission=False)
blender_kit.render(scene, ref_samples, ref_frame,
                        f"{out_dir}/blender_rug_room_cycles_{ref_frame:04d}.exr")
