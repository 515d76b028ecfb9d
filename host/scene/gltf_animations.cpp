// gltf_animations.cpp — glTF animations into the scene's channels: nodes' translation, rotation,
// scale and morph weights, and (KHR_animation_pointer) the lights' and materials' properties mflm
// reads, each channel's keys checked against what its property may take.
#include <algorithm>
#include <cmath>

#include "scene/gltf_parts.h"
#include "util/error.h"

namespace mflm {
namespace {

// The index that starts `rest` ("3/intensity": 3; the rest left in `property`), -1 when none.
int leading_index(const std::string& rest, std::string& property) {
    const std::size_t used = std::min(rest.find_first_not_of("0123456789"), rest.size());
    property = rest.substr(used);
    return used > 0 && used < 9 && (rest[0] != '0' || used == 1) ? std::stoi(rest.substr(0, used)) : -1;
}

// A KHR_animation_pointer channel's target, when it is one mflm reads: a punctual light's
// intensity, colour or spot cone, or a material's base colour, metallic factor, emissive factor
// or emissive strength (the light or material, and the property); else a warning naming it, once.
bool pointer_target(const tinygltf::AnimationChannel& gc, const GltfReader& rd, const Scene& scene,
                    const std::string& what, const Warn& warn, std::vector<std::string>& warned, Channel& ch) {
    const auto ext = gc.target_extensions.find("KHR_animation_pointer");
    if (ext == gc.target_extensions.end() || !ext->second.IsObject() || !ext->second.Has("pointer") ||
        !ext->second.Get("pointer").IsString())
        rd.fail(what + ": a 'pointer' channel without KHR_animation_pointer's pointer");
    const std::string pointer = ext->second.Get("pointer").Get<std::string>();
    const std::string lights = "/extensions/KHR_lights_punctual/lights/", materials = "/materials/", nodes = "/nodes/";
    std::string property;
    if (pointer.compare(0, nodes.size(), nodes) == 0) {  // the node paths' own channels, by pointer
        const int n = leading_index(pointer.substr(nodes.size()), property);
        if (n < 0 || n >= int(scene.nodes.size()))
            rd.fail(what + ": pointer '" + pointer + "' names no node of the file");
        if (property == "/translation") ch.path = Path::Translation;
        else if (property == "/rotation") ch.path = Path::Rotation;
        else if (property == "/scale") ch.path = Path::Scale;
        else if (property == "/weights") ch.path = Path::Weights;
        else property.clear();
        if (!property.empty()) {
            ch.node = n;
            return true;
        }
    } else if (pointer.compare(0, lights.size(), lights) == 0) {
        const int l = leading_index(pointer.substr(lights.size()), property);
        if (l < 0 || l >= int(scene.lights.size()))
            rd.fail(what + ": pointer '" + pointer + "' names no light of the file");
        if (property == "/intensity") ch.path = Path::LightIntensity;
        else if (property == "/color") ch.path = Path::LightColor;
        else if (property == "/spot/innerConeAngle") ch.path = Path::LightInnerCone;
        else if (property == "/spot/outerConeAngle") ch.path = Path::LightOuterCone;
        else property.clear();
        if (!property.empty()) {
            ch.light = l;
            return true;
        }
    } else if (pointer.compare(0, materials.size(), materials) == 0) {
        const int m = leading_index(pointer.substr(materials.size()), property);
        if (m < 0 || m >= int(scene.materials.size()))
            rd.fail(what + ": pointer '" + pointer + "' names no material of the file");
        if (property == "/pbrMetallicRoughness/baseColorFactor") ch.path = Path::MaterialBaseColor;
        else if (property == "/pbrMetallicRoughness/metallicFactor") ch.path = Path::MaterialMetallic;
        else if (property == "/emissiveFactor") ch.path = Path::MaterialEmissive;
        else if (property == "/extensions/KHR_materials_emissive_strength/emissiveStrength")
            ch.path = Path::MaterialEmissiveStrength;
        else property.clear();
        if (!property.empty()) {
            ch.material = m;
            return true;
        }
    }
    if (std::find(warned.begin(), warned.end(), pointer) == warned.end()) {
        warned.push_back(pointer);
        warn(what + ": KHR_animation_pointer '" + pointer + "' is not read (mflm reads the punctual "
             "nodes' translation, rotation, scale and weights, the punctual lights' intensity, color "
             "and spot cones, and the materials' baseColorFactor, metallicFactor, emissiveFactor and "
             "emissiveStrength); ignored");
    }
    return false;
}

// The values a light's or material's channel may take: what the file's own property allows.
void check_pointer_values(const Channel& ch, const std::vector<float>& vals, std::size_t ncomp,
                          const GltfReader& rd, const std::string& what) {
    for (std::size_t i = 0; i < vals.size(); ++i) {
        const float v = vals[i];
        if (ch.light >= 0 && !(std::fabs(v) <= 1e15f))
            rd.fail(what + ": a light's animated value " + std::to_string(v) + " is out of range");
        if (ch.material < 0) continue;
        if (!std::isfinite(v) || std::fabs(v) > 1e15f)
            rd.fail(what + ": a material's animated value " + std::to_string(v) + " is out of range");
        // a cubic spline's tangents may be negative; its values are clamped when sampled
        if (ch.interpolation == Interpolation::CubicSpline && (i / ncomp) % 3 != 1) continue;
        const bool unit = ch.path == Path::MaterialBaseColor || ch.path == Path::MaterialMetallic;
        if (v < 0.0f || (unit && v > 1.0f))
            rd.fail(what + ": a material's animated " +
                    (unit ? std::string("factor must lie in [0, 1]") : std::string("value must be >= 0")) +
                    " (" + std::to_string(v) + ")");
    }
}

// A morph weights channel's keys: as many weights per key as the node's mesh has targets (false,
// with a warning, for a node without any: nothing to animate).
bool read_weights_keys(const tinygltf::Model& model, const tinygltf::AnimationSampler& gs, const GltfReader& rd,
                       const std::string& what, const Warn& warn, Channel& ch) {
    const int mesh = model.nodes[std::size_t(ch.node)].mesh;
    const std::size_t targets =
        mesh >= 0 && !model.meshes[std::size_t(mesh)].primitives.empty() ? model.meshes[std::size_t(mesh)].primitives[0].targets.size() : 0;
    if (targets == 0) {
        warn(what + ": a weights animation of a node without morph targets; ignored");
        return false;
    }
    ch.targets = targets;
    ch.weights = rd.floats(gs.output, 1, what + " output");
    const std::size_t per_key = ch.interpolation == Interpolation::CubicSpline ? 3 : 1;
    if (ch.weights.size() != ch.times.size() * per_key * targets)
        rd.fail(what + ": output count does not match the keyframes times the morph targets");
    return true;
}

}  // namespace

void read_animations(const tinygltf::Model& model, const GltfReader& rd, Scene& scene, const Warn& warn) {
    std::vector<std::string> warned;
    for (std::size_t a = 0; a < model.animations.size(); ++a) {
        const auto& ga = model.animations[a];
        for (std::size_t c = 0; c < ga.channels.size(); ++c) {
            const auto& gc = ga.channels[c];
            std::string what = "animation " + std::to_string(a) + " channel " + std::to_string(c);
            Channel ch;
            if (gc.target_path == "translation") ch.path = Path::Translation;
            else if (gc.target_path == "rotation") ch.path = Path::Rotation;
            else if (gc.target_path == "scale") ch.path = Path::Scale;
            else if (gc.target_path == "weights") ch.path = Path::Weights;
            else if (gc.target_path == "pointer") {
                if (!pointer_target(gc, rd, scene, what, warn, warned, ch)) continue;
            } else {
                warn(what + ": '" + gc.target_path + "' animation is not supported; ignored");
                continue;
            }
            const bool pointed = ch.light >= 0 || ch.material >= 0;
            if (ch.node < 0 && !pointed && (gc.target_node < 0 || gc.target_node >= static_cast<int>(model.nodes.size())))
                rd.fail(what + ": target node " + std::to_string(gc.target_node) +
                        " does not exist");
            if (gc.sampler < 0 || gc.sampler >= static_cast<int>(ga.samplers.size()))
                rd.fail(what + ": sampler " + std::to_string(gc.sampler) + " does not exist");
            if (ch.node < 0) ch.node = pointed ? -1 : gc.target_node;  // (a node's pointer names it)
            const auto& gs = ga.samplers[static_cast<std::size_t>(gc.sampler)];
            if (gs.interpolation == "STEP") ch.interpolation = Interpolation::Step;
            else if (gs.interpolation == "CUBICSPLINE") ch.interpolation = Interpolation::CubicSpline;
            else ch.interpolation = Interpolation::Linear;
            ch.times = rd.floats(gs.input, 1, what + " input");
            if (ch.times.empty()) rd.fail(what + ": a sampler without keyframes");
            for (std::size_t k = 1; k < ch.times.size(); ++k)
                if (ch.times[k] < ch.times[k - 1])
                    rd.fail(what + ": keyframe times are not increasing");
            if (ch.path == Path::Weights) {
                if (read_weights_keys(model, gs, rd, what, warn, ch)) scene.channels.push_back(std::move(ch));
                continue;
            }
            const int ncomp = ch.path == Path::Rotation || ch.path == Path::MaterialBaseColor ? 4
                              : ch.path == Path::Translation || ch.path == Path::Scale || ch.path == Path::LightColor ||
                                        ch.path == Path::MaterialEmissive
                                  ? 3
                                  : 1;
            auto vals = rd.floats(gs.output, ncomp, what + " output");
            std::size_t per_key = ch.interpolation == Interpolation::CubicSpline ? 3 : 1;
            if (vals.size() != ch.times.size() * per_key * static_cast<std::size_t>(ncomp))
                rd.fail(what + ": output count does not match the keyframe count");
            check_pointer_values(ch, vals, std::size_t(ncomp), rd, what);
            for (std::size_t v = 0; v < vals.size() / static_cast<std::size_t>(ncomp); ++v) {
                const float* q = &vals[v * static_cast<std::size_t>(ncomp)];
                ch.values.push_back(glm::vec4(q[0], ncomp > 1 ? q[1] : 0.0f, ncomp > 2 ? q[2] : 0.0f,
                                              ncomp == 4 ? q[3] : 0.0f));
            }
            scene.channels.push_back(std::move(ch));
        }
    }
}


}  // namespace mflm
