# cycles_reference.py — the Cycles reference of the Blender-made scenes: every material turned
# into a pure diffuse shader (plus its emission), then one frame path-traced (64 bounces, no
# clamping, no denoising, Standard view transform, black world) into a linear 32-bit EXR.
import bpy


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
