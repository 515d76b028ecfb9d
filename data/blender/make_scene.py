# make_scene.py — builds a small animated room in Blender, exports it with Blender's own glTF
# exporter (the files our users feed mflm), then path-traces a reference frame with Cycles
# (diffuse and emission shaders only, Standard view transform, no denoising, linear EXR).
#   blender -b --factory-startup --python data/blender/make_scene.py -- OUT_DIR [FRAME [SAMPLES]]
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_kit  # noqa: E402

out_dir, ref_frame, ref_samples = blender_kit.command_line(20, 1024)
scene = blender_kit.new_scene(48, 160, 120)


def material(name, rgb, emission=None, strength=1.0, double_sided=False):
    return blender_kit.material(name, rgb, emission, strength, double_sided=double_sided)


wall = material("wall", (0.7, 0.7, 0.7))
red = material("red", (0.7, 0.1, 0.1))
card = material("card", (0.2, 0.6, 0.2), double_sided=True)
light = material("light", (0.0, 0.0, 0.0), emission=(1.0, 0.9, 0.8), strength=5.0)

blender_kit.box("room", (4.0, 4.0, 3.0), (0.0, 0.0, 1.5), wall, inward=True)
blender_kit.box("cube", (0.6, 0.6, 0.6), (-1.0, 0.0, 0.3), red)
bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.0, 2.99))
lamp = bpy.context.active_object
lamp.name = "lamp"
lamp.rotation_euler = (3.14159265, 0.0, 0.0)  # facing down
lamp.data.materials.append(light)
bpy.ops.mesh.primitive_plane_add(size=0.8, location=(1.0, 1.0, 1.0))
panel = bpy.context.active_object
panel.name = "card"
panel.rotation_euler = (1.2, 0.0, 0.4)
panel.data.materials.append(card)

# the cube slides from frame 10 to 40 (animation times start after 0)
cube = bpy.data.objects["cube"]
cube.location = (-1.0, 0.0, 0.3)
cube.keyframe_insert(data_path="location", frame=10)
cube.location = (1.0, -0.5, 0.3)
cube.keyframe_insert(data_path="location", frame=40)

bpy.ops.object.camera_add(location=(0.0, -1.9, 1.5), rotation=(1.45, 0.0, 0.0))
bpy.context.active_object.name = "camera"
scene.camera = bpy.context.active_object

for fmt, ext in (("GLB", "glb"), ("GLTF_EMBEDDED", "gltf")):
    bpy.ops.export_scene.gltf(filepath=f"{out_dir}/blender_room.{ext}", export_format=fmt,
                              export_cameras=True, export_lights=False, export_apply=True,
                              export_animations=True)
print("exported", out_dir)

# the reference: the same scene path-traced with pure diffuse shaders and front-only (glTF: one-sided) emission
blender_kit.diffuse_and_emission_only(one_sided_emission=True)
blender_kit.render(scene, ref_samples, ref_frame,
                        f"{out_dir}/blender_room_cycles_{ref_frame:04d}.exr")
