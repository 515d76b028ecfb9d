# make_fade_room.py — a room lit by a point lamp and a ceiling panel whose emission fades (its
# Emission Strength keyed LINEAR from 6 at frame 1 to 1.5 at frame 9), exported with Blender's own
# glTF exporter. Blender 3.4 exports no material animation, so the panel's fade is then written
# into the .glb as the KHR_animation_pointer channel an exporter that does would write
# (/materials/N/extensions/KHR_materials_emissive_strength/emissiveStrength, the same keys at
# frame / 24 s). Frames 1 and 9 are path-traced with Cycles as the references (as
# make_lamp_room.py: diffuse shaders only, Standard view transform, no denoising, linear EXR).
#   blender -b --factory-startup --python data/blender/make_fade_room.py -- OUT_DIR [FRAME [SAMPLES]]
# (FRAME: the second reference frame, 9 by default; frame 1 is always rendered)
import json
import os
import struct
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_kit  # noqa: E402

out_dir, last_frame, ref_samples = blender_kit.command_line(9, 1024)
KEYS = ((1, 6.0), (9, 1.5))  # (frame, emission strength)
scene = blender_kit.new_scene(9, 160, 120)

wall = blender_kit.material("wall", (0.7, 0.7, 0.7), double_sided=False)
blue = blender_kit.material("blue", (0.1, 0.2, 0.7), double_sided=False)
panel_mat = blender_kit.material("panel", (0.7, 0.7, 0.7), emission=(1.0, 0.9, 0.8), strength=KEYS[0][1],
                                 double_sided=False)
blender_kit.box("room", (4.0, 4.0, 3.0), (0.0, 0.0, 1.5), wall, inward=True)
blender_kit.box("cube", (0.6, 0.6, 0.6), (0.8, 0.6, 0.3), blue)
bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0.0, 0.4, 2.98), rotation=(3.14159265, 0.0, 0.0))
panel = bpy.context.active_object  # facing down
panel.name = "panel"
panel.scale = (1.2, 0.8, 1.0)
bpy.ops.object.transform_apply(location=False, rotation=True, scale=True)
panel.data.materials.append(panel_mat)

bulb = bpy.data.lights.new("bulb", "POINT")
bulb.energy = 25.0
bulb.shadow_soft_size = 0.0
ob = bpy.data.objects.new("bulb", bulb)
ob.location = (-1.0, -0.5, 1.8)
scene.collection.objects.link(ob)

bpy.ops.object.camera_add(location=(0.0, -1.9, 1.5), rotation=(1.45, 0.0, 0.0))
bpy.context.active_object.name = "camera"
scene.camera = bpy.context.active_object

scene.frame_set(1)
glb = f"{out_dir}/blender_fade_room.glb"
bpy.ops.export_scene.gltf(filepath=glb, export_format="GLB", export_cameras=True, export_lights=True,
                          export_apply=True)


def add_fade_channel(path):
    """The panel's strength keys as a KHR_animation_pointer channel (LINEAR) in the .glb."""
    with open(path, "rb") as f:
        data = f.read()
    json_len = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + json_len])
    bin_len = struct.unpack_from("<I", data, 20 + json_len)[0]
    binary = bytearray(data[28 + json_len:28 + json_len + bin_len])
    material = next(i for i, m in enumerate(doc["materials"]) if m["name"] == "panel")
    if "KHR_materials_emissive_strength" not in doc["materials"][material].get("extensions", {}):
        raise SystemExit("the exporter wrote the panel without KHR_materials_emissive_strength")
    times = [frame / 24.0 for frame, _ in KEYS]
    values = [v for _, v in KEYS]
    accessors = []
    for floats, extra in ((times, {"min": [min(times)], "max": [max(times)]}), (values, {})):
        while len(binary) % 4:
            binary.append(0)
        doc["bufferViews"].append({"buffer": 0, "byteOffset": len(binary), "byteLength": 4 * len(floats)})
        binary += struct.pack(f"<{len(floats)}f", *floats)
        doc["accessors"].append({"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
                                 "count": len(floats), "type": "SCALAR", **extra})
        accessors.append(len(doc["accessors"]) - 1)
    pointer = f"/materials/{material}/extensions/KHR_materials_emissive_strength/emissiveStrength"
    doc.setdefault("animations", []).append({
        "name": "panel_fade",
        "samplers": [{"input": accessors[0], "output": accessors[1], "interpolation": "LINEAR"}],
        "channels": [{"sampler": 0, "target": {"path": "pointer",
                                               "extensions": {"KHR_animation_pointer": {"pointer": pointer}}}}]})
    used = doc.setdefault("extensionsUsed", [])
    if "KHR_animation_pointer" not in used:
        used.append("KHR_animation_pointer")
    doc["buffers"][0]["byteLength"] = len(binary)
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    while len(binary) % 4:
        binary.append(0)
    out = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary))
    out += struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(binary), 0x004E4942) + binary
    with open(path, "wb") as f:
        f.write(out)


add_fade_channel(glb)
print("exported", out_dir)

blender_kit.diffuse_and_emission_only(one_sided_emission=True)
# the Cycles panel's emission, keyed as the exported channel is (LINEAR between the keys)
nt = bpy.data.materials["panel"].node_tree
emission = next(n for n in nt.nodes if n.type == "EMISSION" and n.inputs["Strength"].default_value > 0)
for frame, value in KEYS:
    emission.inputs["Strength"].default_value = value
    emission.inputs["Strength"].keyframe_insert("default_value", frame=frame)
for fc in nt.animation_data.action.fcurves:
    for kp in fc.keyframe_points:
        kp.interpolation = "LINEAR"
for frame in (1, last_frame):
    blender_kit.render(scene, ref_samples, frame, f"{out_dir}/blender_fade_room_cycles_{frame:04d}.exr")
