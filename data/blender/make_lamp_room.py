# make_lamp_room.py — a room lit by Blender lamps only (a point lamp and a spot, as most Blender
# interiors are lit), exported with Blender's own glTF exporter (KHR_lights_punctual, its default
# "Standard" lighting units), then one frame path-traced with Cycles as the reference (diffuse
# shaders only, Standard view transform, no denoising, linear EXR). The lamps are true points
# (radius 0), as glTF's are; the spot's blend is 0.15.
#   blender -b --factory-startup --python data/blender/make_lamp_room.py -- OUT_DIR [FRAME [SAMPLES]]
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_kit  # noqa: E402

out_dir, ref_frame, ref_samples = blender_kit.command_line(1, 1024)
scene = blender_kit.new_scene(1, 160, 120)


def lamp(name, kind, watts, location, rotation=(0.0, 0.0, 0.0)):
    data = bpy.data.lights.new(name, kind)
    data.energy = watts
    data.shadow_soft_size = 0.0
    ob = bpy.data.objects.new(name, data)
    ob.location = location
    ob.rotation_euler = rotation
    scene.collection.objects.link(ob)
    return ob


wall = blender_kit.material("wall", (0.7, 0.7, 0.7), double_sided=False)
red = blender_kit.material("red", (0.7, 0.1, 0.1), double_sided=False)
blender_kit.box("room", (4.0, 4.0, 3.0), (0.0, 0.0, 1.5), wall, inward=True)
blender_kit.box("cube", (0.6, 0.6, 0.6), (-1.0, 0.3, 0.3), red)
lamp("bulb", "POINT", 100.0, (0.6, 0.4, 2.2))
spot = lamp("spot", "SPOT", 300.0, (-1.0, 0.3, 2.8))  # straight down onto the cube
spot.data.spot_size = math.radians(50.0)
spot.data.spot_blend = 0.15

bpy.ops.object.camera_add(location=(0.0, -1.9, 1.5), rotation=(1.45, 0.0, 0.0))
bpy.context.active_object.name = "camera"
scene.camera = bpy.context.active_object

bpy.ops.export_scene.gltf(filepath=f"{out_dir}/blender_lamp_room.glb", export_format="GLB",
                          export_cameras=True, export_lights=True, export_apply=True)
print("exported", out_dir)

blender_kit.diffuse_and_emission_only(one_sided_emission=True)
blender_kit.render(scene, ref_samples, ref_frame, f"{out_dir}/blender_lamp_room_cycles_{ref_frame:04d}.exr")
