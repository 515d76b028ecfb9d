// gltf_scene.cpp — tinygltf → Scene: the file parsed and its extensions checked, the scene shown,
// its node hierarchy, skins, cameras and lights (materials: gltf_materials.cpp; meshes:
// gltf_meshes.cpp; animation: gltf_animations.cpp), with every accessor checked before it is read.
#include "scene/gltf_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <filesystem>
#include <functional>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "scene/gltf_accessors.h"
#include "scene/gltf_parts.h"
#include "scene/draco_primitive.h"
#include "scene/gltf_prepass.h"
#include "scene/meshopt_views.h"
#include "util/bytes.h"
#include "util/error.h"

namespace mflm {
namespace {

// The scene's origin (Scene::origin): the centre of its box at rest, composed in double, when the
// box lies farther from the file's origin than 8 of its diagonals (float coordinates there would
// keep under 3 bits fewer than at the centre); rounded to floats, so that positions stored as
// floats near it are moved exactly. Else 0: the file's own coordinates.
glm::dvec3 far_origin(const Scene& scene) {
    const std::vector<glm::dmat4> world = scene.world_matrices_double(0.0f);
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const int mi = scene.nodes[n].mesh;
        if (mi < 0) continue;
        for (const auto& prim : scene.meshes[std::size_t(mi)].primitives)
            for (const glm::vec3& p : prim.positions) {
                const glm::dvec3 w(world[n] * glm::dvec4(glm::dvec3(p), 1.0));
                lo = glm::min(lo, w);
                hi = glm::max(hi, w);
            }
    }
    if (!(lo.x <= hi.x)) return glm::dvec3(0.0);
    const glm::dvec3 centre = 0.5 * (lo + hi);
    const double far = std::max({std::fabs(centre.x), std::fabs(centre.y), std::fabs(centre.z)});
    if (!std::isfinite(far) || !(far > 8.0 * glm::length(hi - lo))) return glm::dvec3(0.0);
    return glm::dvec3(glm::vec3(centre));
}

// The scene shown: the one chosen (an index or a name), else the file's default, else the first;
// a file without scenes shows every root node. Nodes outside it lose their meshes and cameras.
void show_scene(const tinygltf::Model& model, const GltfReader& rd, const std::string& scene_choice,
                Scene& scene) {
    int sc = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (!scene_choice.empty()) {
        sc = -1;
        const bool number = scene_choice.find_first_not_of("0123456789") == std::string::npos &&
                            scene_choice.size() < 9;
        for (std::size_t k = 0; k < model.scenes.size(); ++k)
            if (model.scenes[k].name == scene_choice ||
                (number && std::stoi(scene_choice) == int(k)))
                sc = int(k);
        if (sc < 0) {
            std::string names;
            for (std::size_t k = 0; k < model.scenes.size(); ++k)
                names += (k ? ", " : "") + std::to_string(k) +
                         (model.scenes[k].name.empty() ? "" : " '" + model.scenes[k].name + "'");
            rd.fail("no scene '" + scene_choice + "' (" +
                    (names.empty() ? std::string("the file has none") : "it has " + names) + ")");
        }
    }
    if (sc < static_cast<int>(model.scenes.size())) {
        for (int r : model.scenes[static_cast<std::size_t>(sc)].nodes) {
            if (r < 0 || r >= static_cast<int>(model.nodes.size()))
                rd.fail("scene root " + std::to_string(r) + " does not exist");
            scene.roots.push_back(r);
        }
        std::vector<char> shown(scene.nodes.size(), 0);
        std::vector<int> stack(scene.roots.begin(), scene.roots.end());
        while (!stack.empty()) {
            const int n = stack.back();
            stack.pop_back();
            if (shown[std::size_t(n)]) continue;
            shown[std::size_t(n)] = 1;
            for (int c : scene.nodes[std::size_t(n)].children) stack.push_back(c);
        }
        for (std::size_t i = 0; i < scene.nodes.size(); ++i)
            if (!shown[i]) {
                scene.nodes[i].mesh = -1;
                scene.nodes[i].camera = -1;
                scene.nodes[i].light = -1;
            }
    } else {
        for (std::size_t i = 0; i < scene.nodes.size(); ++i)
            if (scene.nodes[i].parent < 0) scene.roots.push_back(static_cast<int>(i));
    }
}

// The file parsed by tinygltf (after the prepass) with its EXT_meshopt_compression views decoded;
// tinygltf's own warnings go to *wrn.
tinygltf::Model parse_model(const std::vector<unsigned char>& bytes, const std::string& path,
                            bool binary, std::string* wrn_out) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, wrn;
    const std::string base_dir = std::filesystem::path(path).parent_path().string();
    if (bytes.size() > 0xffffffffu) throw InputError(path + ": the scene file is over 4 GiB");
    const PrepassedGltf input = gltf_prepass(bytes, binary, path);
    const auto size = static_cast<unsigned int>(input.bytes.size());
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &wrn, input.bytes.data(), size, base_dir)
               : loader.LoadASCIIFromString(&model, &err, &wrn,
                                            reinterpret_cast<const char*>(input.bytes.data()),
                                            size, base_dir);
    if (!ok) {
        if (err.empty()) err = "could not be parsed";
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        for (auto& ch : err) if (ch == '\n') ch = ';';
        throw InputError(path + ": invalid glTF: " + err);
    }
    decode_meshopt_views(model, input.placeholders, path);
    *wrn_out = wrn;
    return model;
}

// A required extension we do not implement means the file cannot be read right (the glTF spec:
// refuse it); one only used is ignored with a word.
void check_extensions(const tinygltf::Model& model, const GltfReader& rd, const Warn& warn) {
    auto implemented = [](const std::string& e) {
        return e == "KHR_materials_emissive_strength" || e == "KHR_mesh_quantization" ||
               e == "KHR_texture_transform" || e == "KHR_draco_mesh_compression" ||
               e == "EXT_meshopt_compression" || e == "KHR_lights_punctual" ||
               e == "KHR_animation_pointer";  // (a pointer mflm does not read is warned about)
    };
    for (const auto& e : model.extensionsRequired)
        if (!implemented(e))
            rd.fail("requires the glTF extension " + e + ", which mflm does not implement");
    for (const auto& e : model.extensionsUsed)
        if (!implemented(e)) warn("uses the glTF extension " + e + ", which mflm ignores");
}

// KHR_lights_punctual's lights, each checked: a known type, a finite colour and intensity of no
// less than zero, spot cones with 0 <= inner <= outer <= pi/2. The intensity is photometric
// (candela; directional: lux) and becomes radiometric at kLumensPerWatt. (`range`, a cut-off
// hint, is not read: the light falls off as the inverse square of the distance.)
void read_lights(const tinygltf::Model& model, const GltfReader& rd, Scene& scene) {
    for (std::size_t i = 0; i < model.lights.size(); ++i) {
        const auto& gl = model.lights[i];
        Light light;
        light.name = gl.name.empty() ? "light" + std::to_string(i) : gl.name;
        const std::string what = "light '" + light.name + "'";
        if (gl.type == "point") light.kind = LightKind::Point;
        else if (gl.type == "spot") light.kind = LightKind::Spot;
        else if (gl.type == "directional") light.kind = LightKind::Directional;
        else rd.fail(what + ": unknown type '" + gl.type + "' (point, spot or directional)");
        if (!gl.color.empty() && gl.color.size() != 3) rd.fail(what + ": its color must have 3 components");
        const glm::vec3 colour = vec3_or(gl.color, glm::vec3(1.0f));
        // (a bound that keeps colour x intensity, and a spot's or a sun's power, finite in float)
        const auto sane = [](double v) { return v >= 0.0 && v <= 1e30; };
        if (!sane(gl.intensity) || !sane(colour.x) || !sane(colour.y) || !sane(colour.z) ||
            !(double(colour.x) * gl.intensity <= 1e30 && double(colour.y) * gl.intensity <= 1e30 &&
              double(colour.z) * gl.intensity <= 1e30))
            rd.fail(what + ": its colour and intensity must be finite and not negative (at most 1e30)");
        light.colour = colour;
        light.file_intensity = float(gl.intensity);
        light.intensity = colour * (light.file_intensity / kLumensPerWatt);
        if (light.kind == LightKind::Spot) {
            const double inner = gl.spot.innerConeAngle, outer = gl.spot.outerConeAngle;
            // (inner == outer, a hard edge, is what Blender writes for a spot without blend)
            if (!(inner >= 0.0 && inner <= outer && outer > 0.0 && outer <= 1.5707963267948966))
                rd.fail(what + ": its cone angles must be 0 <= inner <= outer <= pi/2, outer > 0");
            light.inner_cone = float(inner);
            light.outer_cone = float(outer);
        }
        scene.lights.push_back(light);
    }
}

// A node's KHR_lights_punctual light, checked.
int node_light(const tinygltf::Node& gn, const GltfReader& rd, const Scene& scene, const std::string& what) {
    const auto ext = gn.extensions.find("KHR_lights_punctual");
    if (ext == gn.extensions.end()) return -1;
    if (!ext->second.IsObject() || !ext->second.Has("light") || !ext->second.Get("light").IsNumber())
        rd.fail(what + ": KHR_lights_punctual without a light index");
    const double l = ext->second.Get("light").GetNumberAsDouble();
    if (!(l >= 0.0 && l < double(scene.lights.size())) || l != std::floor(l))
        rd.fail(what + ": light " + std::to_string(l) + " does not exist");
    return int(l);
}

void read_cameras(const tinygltf::Model& model, const GltfReader& rd, Scene& scene) {
    for (std::size_t i = 0; i < model.cameras.size(); ++i) {
        const auto& gc = model.cameras[i];
        Camera cam;
        cam.name = gc.name.empty() ? "camera" + std::to_string(i) : gc.name;
        if (gc.type == "perspective") {
            cam.yfov = static_cast<float>(gc.perspective.yfov);
            cam.aspect = static_cast<float>(gc.perspective.aspectRatio);
            cam.znear = static_cast<float>(gc.perspective.znear);
            cam.zfar = static_cast<float>(gc.perspective.zfar);
        } else if (gc.type == "orthographic") {
            cam.orthographic = true;
            cam.xmag = static_cast<float>(gc.orthographic.xmag);
            cam.ymag = static_cast<float>(gc.orthographic.ymag);
            cam.znear = static_cast<float>(gc.orthographic.znear);
            cam.zfar = static_cast<float>(gc.orthographic.zfar);
            if (!(std::fabs(cam.xmag) > 0.0f) || !(std::fabs(cam.ymag) > 0.0f) ||
                !std::isfinite(cam.xmag) || !std::isfinite(cam.ymag))
                rd.fail("camera '" + cam.name + "': orthographic xmag and ymag must be finite and "
                        "not zero");
            cam.xmag = std::fabs(cam.xmag);
            cam.ymag = std::fabs(cam.ymag);
        } else {
            rd.fail("camera '" + cam.name + "' has the unknown type '" + gc.type + "'");
        }
        scene.cameras.push_back(cam);
    }
}

// Every skin: its joints (nodes of the file) and inverse bind matrices (identity when not given).
void read_skins(const tinygltf::Model& model, const GltfReader& rd, Scene& scene) {
    for (std::size_t i = 0; i < model.skins.size(); ++i) {
        const auto& gs = model.skins[i];
        Skin skin;
        skin.name = gs.name.empty() ? "skin" + std::to_string(i) : gs.name;
        const std::string what = "skin '" + skin.name + "'";
        if (gs.joints.empty()) rd.fail(what + " has no joints");
        for (int j : gs.joints) {
            if (j < 0 || j >= int(model.nodes.size()))
                rd.fail(what + ": joint node " + std::to_string(j) + " does not exist");
            skin.joints.push_back(j);
        }
        skin.inverse_bind.assign(skin.joints.size(), glm::dmat4(1.0));
        if (gs.inverseBindMatrices >= 0) {
            const std::vector<float> m = rd.floats(gs.inverseBindMatrices, 16, what + " inverseBindMatrices");
            if (m.size() < 16 * skin.joints.size())
                rd.fail(what + ": fewer inverse bind matrices than joints");
            for (std::size_t j = 0; j < skin.joints.size(); ++j)
                for (int k = 0; k < 16; ++k) glm::value_ptr(skin.inverse_bind[j])[k] = double(m[16 * j + std::size_t(k)]);
        }
        scene.skins.push_back(std::move(skin));
    }
}

// A skinned node's joints must be its skin's.
void check_skinned_node(const Scene& scene, const Node& n, const GltfReader& rd) {
    const std::size_t joints = scene.skins[std::size_t(n.skin)].joints.size();
    for (const Primitive& p : scene.meshes[std::size_t(n.mesh)].primitives)
        for (std::size_t k = 0; k < p.joints.size(); ++k)
            if (p.weights[k] > 0.0f && p.joints[k] >= joints)
                rd.fail("node '" + n.name + "': joint " + std::to_string(p.joints[k]) + " of its mesh is past its skin's " +
                        std::to_string(joints) + " joints");
}

void read_nodes(const tinygltf::Model& model, const GltfReader& rd, Scene& scene, const Warn& warn) {
    scene.nodes.resize(model.nodes.size());
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        const auto& gn = model.nodes[i];
        Node& n = scene.nodes[i];
        n.name = gn.name.empty() ? "node" + std::to_string(i) : gn.name;
        std::string what = "node '" + n.name + "'";
        if (gn.mesh >= static_cast<int>(model.meshes.size()))
            rd.fail(what + ": mesh " + std::to_string(gn.mesh) + " does not exist");
        if (gn.camera >= static_cast<int>(model.cameras.size()))
            rd.fail(what + ": camera " + std::to_string(gn.camera) + " does not exist");
        n.mesh = gn.mesh;
        n.camera = gn.camera;
        n.light = node_light(gn, rd, scene, what);
        // a node's own morph weights: its own copy of the mesh, blended at them
        if (gn.mesh >= 0 && !gn.weights.empty() &&
            gn.weights != model.meshes[std::size_t(gn.mesh)].weights) {
            n.mesh = int(scene.meshes.size());
            scene.meshes.push_back(build_mesh(model, rd, scene, warn, std::size_t(gn.mesh), gn.weights));
        }
        if (gn.skin >= int(scene.skins.size()))
            rd.fail(what + ": skin " + std::to_string(gn.skin) + " does not exist");
        if (gn.skin >= 0 && n.mesh >= 0) {
            n.skin = gn.skin;
            check_skinned_node(scene, n, rd);
        }
        if (gn.matrix.size() == 16) {
            glm::dmat4 m;
            for (int k = 0; k < 16; ++k) glm::value_ptr(m)[k] = gn.matrix[k];
            n.matrix = m;
        }
        if (gn.translation.size() == 3)
            n.translation = glm::dvec3(gn.translation[0], gn.translation[1], gn.translation[2]);
        if (gn.scale.size() == 3) n.scale = glm::dvec3(gn.scale[0], gn.scale[1], gn.scale[2]);
        if (gn.rotation.size() == 4)
            n.rotation = glm::normalize(
                glm::dquat(gn.rotation[3], gn.rotation[0], gn.rotation[1], gn.rotation[2]));
        auto finite = [](const std::vector<double>& v) {
            return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
        };
        if (!finite(gn.matrix) || !finite(gn.translation) || !finite(gn.scale) ||
            !finite(gn.rotation))
            rd.fail(what + ": its transform is not finite");
        for (int c : gn.children) {
            if (c < 0 || c >= static_cast<int>(model.nodes.size()))
                rd.fail(what + ": child " + std::to_string(c) + " does not exist");
            if (scene.nodes[static_cast<std::size_t>(c)].parent >= 0)
                rd.fail("node " + std::to_string(c) + " has two parents");
            scene.nodes[static_cast<std::size_t>(c)].parent = static_cast<int>(i);
            n.children.push_back(c);
        }
    }
    // a cycle would make some node its own ancestor
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
        int p = scene.nodes[i].parent;
        for (std::size_t steps = 0; p >= 0; ++steps) {
            if (steps > scene.nodes.size()) rd.fail("the node hierarchy has a cycle");
            p = scene.nodes[static_cast<std::size_t>(p)].parent;
        }
    }
}

}  // namespace

Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings,
                      const std::string& scene_choice) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path + ": no such scene file");
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".glb" && ext != ".gltf")
        throw InputError(path + ": not a glTF file (expected .gltf or .glb)");
    return load_gltf_scene_from_memory(read_whole_file(path, "scene file"), path, ext == ".glb",
                                       warnings, scene_choice);
}

Scene load_gltf_scene_from_memory(const std::vector<unsigned char>& bytes, const std::string& path,
                                  bool binary, std::vector<std::string>* warnings,
                                  const std::string& scene_choice) {
    auto warn = [&](const std::string& w) {
        if (warnings) warnings->push_back(path + ": " + w);
    };
    std::string wrn;
    const tinygltf::Model model = parse_model(bytes, path, binary, &wrn);
    GltfReader rd(model, path);
    check_extensions(model, rd, warn);

    Scene scene;
    scene.path = path;
    scene.name = std::filesystem::path(path).stem().string();
    scene.content_hash = fnv1a(bytes.data(), bytes.size());
    read_materials(model, rd, scene, warn);
    read_textures(model, rd, scene);
    for (std::size_t i = 0; i < model.meshes.size(); ++i)
        scene.meshes.push_back(build_mesh(model, rd, scene, warn, i, model.meshes[i].weights));
    read_cameras(model, rd, scene);
    read_lights(model, rd, scene);
    read_skins(model, rd, scene);
    read_nodes(model, rd, scene, warn);
    show_scene(model, rd, scene_choice, scene);
    read_animations(model, rd, scene, warn);
    if (!wrn.empty()) warn(wrn);
    scene.origin = far_origin(scene);
    return scene;
}

}  // namespace mflm
