# make_cornell.py — the Cornell box (the published geometry, in metres) modelled in Blender as a
# modeller who never looks at normals leaves it: every face's normal points *out* of the box,
# every material double-sided (Blender's default, exported as doubleSided), the lamp a plane
# 0.1 mm under the ceiling; the short block slides. Exported with Blender's own glTF exporter,
# then one frame path-traced with Cycles as the reference (diffuse and emission shaders only,
# Standard view transform, no denoising, linear EXR).
#   blender -b --factory-startup --python data/blender/make_cornell.py -- OUT_DIR [FRAME [SAMPLES]]
import os
import sys

import bmesh
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_kit  # noqa: E402
from mathutils import Vector

out_dir, ref_frame, ref_samples = blender_kit.command_line(12, 2048)
scene = blender_kit.new_scene(24, 128, 128)


def P(x, y, z):
    """A point of the published data (mm, y up) in Blender's frame (m, z up); the exporter
    turns it back to glTF's y up."""
    return Vector((x / 1000.0, -z / 1000.0, y / 1000.0))


def material(name, rgb, emission=None, strength=1.0):
    return blender_kit.material(name, rgb, emission, strength, specular=0.0)


def mesh_object(name, quads, mat, outward_from):
    """An object of planar quads, each turned so that its normal points away from
    `outward_from` (the box's inside, or the block's centre)."""
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    for q in quads:
        vs = [bm.verts.new(p) for p in q]
        f = bm.faces.new(vs)
        f.normal_update()
        if f.normal.dot(f.calc_center_median() - outward_from) < 0:
            f.normal_flip()
    bm.to_mesh(me)
    bm.free()
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    ob.data.materials.append(mat)
    return ob


white = material("white", (0.725, 0.71, 0.68))
red = material("red", (0.63, 0.065, 0.05))
green = material("green", (0.14, 0.45, 0.091))
light = material("light", (0.78, 0.78, 0.78), emission=(1.0, 12.0 / 17.0, 4.0 / 17.0), strength=17.0)

inside = P(278, 274, 280)
mesh_object("room", [
    [P(552.8, 0, 0), P(0, 0, 0), P(0, 0, 559.2), P(549.6, 0, 559.2)],                # floor
    [P(556, 548.8, 0), P(556, 548.8, 559.2), P(0, 548.8, 559.2), P(0, 548.8, 0)],    # ceiling
    [P(549.6, 0, 559.2), P(0, 0, 559.2), P(0, 548.8, 559.2), P(556, 548.8, 559.2)],  # back
], white, inside)
mesh_object("red_wall", [[P(552.8, 0, 0), P(549.6, 0, 559.2), P(556, 548.8, 559.2), P(556, 548.8, 0)]],
            red, inside)
mesh_object("green_wall", [[P(0, 0, 559.2), P(0, 0, 0), P(0, 548.8, 0), P(0, 548.8, 559.2)]],
            green, inside)
# the lamp 0.1 mm under the ceiling; its normal points up, out of the box, like the walls'
mesh_object("light", [[P(343, 548.7, 227), P(343, 548.7, 332), P(213, 548.7, 332), P(213, 548.7, 227)]],
            light, P(278, 0, 280))


def block(name, top, h):
    c = sum((P(x, h / 2, z) for x, z in top), Vector()) / 4
    quads = [[P(x, h, z) for x, z in top]]
    for k in range(4):
        (ax, az), (bx, bz) = top[k], top[(k + 1) % 4]
        quads.append([P(ax, 0, az), P(bx, 0, bz), P(bx, h, bz), P(ax, h, az)])
    return mesh_object(name, quads, white, c)


block("tall_block", [(423, 247), (265, 296), (314, 456), (472, 406)], 330)
short = block("short_block", [(130, 65), (82, 225), (240, 272), (290, 114)], 165)
# the short block slides from frame 1 to 24 (glTF times from 0)
short.location = (0.0, 0.0, 0.0)
short.keyframe_insert(data_path="location", frame=1)
short.location = (-0.06, 0.05, 0.0)
short.keyframe_insert(data_path="location", frame=24)

# the published camera: 35 mm lens, 25 mm film, at (278, 273, -800) looking down +z
bpy.ops.object.camera_add(location=P(278, 273, -800), rotation=(1.5707963, 0.0, 3.1415927))
cam = bpy.context.active_object
cam.name = "camera"
cam.data.lens = 35.0
cam.data.sensor_width = 25.0
cam.data.sensor_fit = "HORIZONTAL"
scene.camera = cam

bpy.ops.export_scene.gltf(filepath=f"{out_dir}/blender_cornell.glb", export_format="GLB",
                          export_cameras=True, export_lights=False, export_apply=True,
                          export_animations=True)
print("exported", out_dir)

# the reference: the same scene path-traced with pure diffuse shaders and two-sided (the lamp is double-sided) emission
blender_kit.diffuse_and_emission_only(one_sided_emission=False)
blender_kit.render(scene, ref_samples, ref_frame,
                        f"{out_dir}/blender_cornell_cycles_{ref_frame:04d}.exr")
