# blender_kit.py — what the scripts that make our Blender scenes share: the command line, a new
# scene, a Principled material, and the Cycles reference (every material turned into a pure
# diffuse shader plus its emission, one frame path-traced with 64 bounces, no clamping, no
# denoising, Standard view transform, black world, into a linear 32-bit EXR).
import sys

import bpy


def command_line(default_frame, default_samples):
    """OUT_DIR [FRAME [SAMPLES]] after '--': (out_dir, frame, samples)."""
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    return (args[0] if args else "data", int(args[1]) if len(args) > 1 else default_frame,
            int(args[2]) if len(args) > 2 else default_samples)


def new_scene(last_frame, width, height):
    """An empty scene at 24 fps, frames 1..last_frame; width x height is the exported camera's
    aspect ratio and the reference's size."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.frame_start = 1
    scene.frame_end = last_frame
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    return scene


def material(name, rgb, emission=None, strength=1.0, double_sided=True, specular=None):
    """A rough, non-metal Principled material; double_sided is Blender's backface setting,
    exported as glTF doubleSided; specular None leaves Blender's default."""
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    m.use_backface_culling = not double_sided
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Metallic"].default_value = 0.0
    bsdf.inputs["Roughness"].default_value = 1.0
    if specular is not None:
        bsdf.inputs["Specular"].default_value = specular
    if emission is not None:
        bsdf.inputs["Emission"].default_value = (*emission, 1.0)
        bsdf.inputs["Emission Strength"].default_value = strength
    return m


def box(name, size, location, mat, inward=False):
    """A box of `size` centred at `location` with material `mat`; inward: its normals flipped
    (a room seen from inside)."""
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=location)
    ob = bpy.context.active_object
    ob.name = name
    ob.scale = size
    bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
    if inward:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="SELECT")
        bpy.ops.mesh.flip_normals()
        bpy.ops.object.mode_set(mode="OBJECT")
    ob.data.materials.append(mat)
    return ob


def diffuse_and_emission_only(one_sided_emission):
    """Principled materials -> diffuse + emission. one_sided_emission: emit from the front only
    (glTF's reading of a single-sided emitter); else from both sides, as a double-sided one."""
    for m in bpy.data.materials:
        nt = m.node_tree
        bsdf = nt.nodes["Principled BSDF"]
        base = tuple(bsdf.inputs["Base Color"].default_value)
        emit = tuple(bsdf.inputs["Emission"].default_value)
        strength = bsdf.inputs["Emission Strength"].default_value
        for n in list(nt.nodes):
            nt.nodes.remove(n)
        out = nt.nodes.new("ShaderNodeOutputMaterial")
        diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
        diffuse.inputs["Color"].default_value = base
        if not (strength > 0 and sum(emit[:3]) > 0):
            nt.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
            continue
        emission = nt.nodes.new("ShaderNodeEmission")
        emission.inputs["Color"].default_value = emit
        emission.inputs["Strength"].default_value = strength
        light = emission.outputs["Emission"]
        if one_sided_emission:
            geometry = nt.nodes.new("ShaderNodeNewGeometry")
            black = nt.nodes.new("ShaderNodeEmission")
            black.inputs["Strength"].default_value = 0.0
            mix = nt.nodes.new("ShaderNodeMixShader")
            nt.links.new(geometry.outputs["Backfacing"], mix.inputs["Fac"])
            nt.links.new(emission.outputs["Emission"], mix.inputs[1])
            nt.links.new(black.outputs["Emission"], mix.inputs[2])
            light = mix.outputs["Shader"]
        add = nt.nodes.new("ShaderNodeAddShader")
        nt.links.new(diffuse.outputs["BSDF"], add.inputs[0])
        nt.links.new(light, add.inputs[1])
        nt.links.new(add.outputs["Shader"], out.inputs["Surface"])


def render(scene, samples, frame, path):
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.max_bounces = 64
    scene.cycles.diffuse_bounces = 64
    scene.cycles.sample_clamp_direct = 0.0
    scene.cycles.sample_clamp_indirect = 0.0
    scene.view_settings.view_transform = "Standard"
    scene.world = bpy.data.worlds.new("black")
    scene.world.color = (0.0, 0.0, 0.0)
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = path
    scene.frame_set(frame)
    bpy.ops.render.render(write_still=True)
    print("reference", path)
