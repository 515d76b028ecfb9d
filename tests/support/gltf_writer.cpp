// gltf_writer.cpp — the tests' glTF writer (test_scenes.h): a GScene as a .gltf with its data in a
// base64 data URI, or as a .glb; each part of the document (materials, meshes, cameras, lights,
// pointer channels, skins) written by a function of its own.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "support/test_scenes.h"

namespace mflm::testing {
namespace {

using nlohmann::json;

std::string base64(const std::vector<unsigned char>& in) {
    static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        std::uint32_t v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
        out += tbl[(v >> 18) & 63];
        out += tbl[(v >> 12) & 63];
        out += tbl[(v >> 6) & 63];
        out += tbl[v & 63];
    }
    if (i + 1 == in.size()) {
        std::uint32_t v = in[i] << 16;
        out += tbl[(v >> 18) & 63];
        out += tbl[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == in.size()) {
        std::uint32_t v = (in[i] << 16) | (in[i + 1] << 8);
        out += tbl[(v >> 18) & 63];
        out += tbl[(v >> 12) & 63];
        out += tbl[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

struct Blob {
    std::vector<unsigned char> bytes;
    json views = json::array(), accessors = json::array();
    int add(const void* data, std::size_t n, int comp_type, std::size_t count, const char* type,
            json extra = json::object()) {
        while (bytes.size() % 4) bytes.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", bytes.size()}, {"byteLength", n}};
        const auto* p = static_cast<const unsigned char*>(data);
        bytes.insert(bytes.end(), p, p + n);
        views.push_back(v);
        json a = {{"bufferView", views.size() - 1}, {"componentType", comp_type}, {"count", count}, {"type", type}};
        for (auto& [k, val] : extra.items()) a[k] = val;
        accessors.push_back(a);
        return static_cast<int>(accessors.size() - 1);
    }
    // key times as an accessor with its bounds (an animation sampler's input)
    int times(const std::vector<float>& t) {
        return add(t.data(), t.size() * 4, 5126, t.size(), "SCALAR", {{"min", {t.front()}}, {"max", {t.back()}}});
    }
};

// The document being written: its buffer, nodes and animation.
struct Writer {
    Blob blob;
    json doc, nodes = json::array(), roots = json::array(), channels = json::array(), samplers = json::array();
    std::vector<std::size_t> skinned;  // meshes with a skin, in skin order

    void use(const char* extension) {
        if (!doc.contains("extensionsUsed")) doc["extensionsUsed"] = json::array();
        doc["extensionsUsed"].push_back(extension);
    }
    void channel(int input, int output, const std::string& interpolation, json target) {
        samplers.push_back({{"input", input}, {"output", output}, {"interpolation", interpolation}});
        channels.push_back({{"sampler", samplers.size() - 1}, {"target", target}});
    }
    // a node's LINEAR translation keys
    void translation_keys(std::size_t node, const std::vector<float>& t, const std::vector<glm::vec3>& keys,
                          const std::string& interpolation = "LINEAR") {
        const int ta = blob.times(t);
        const int va = blob.add(keys.data(), keys.size() * 12, 5126, keys.size(), "VEC3");
        channel(ta, va, interpolation, {{"node", node}, {"path", "translation"}});
    }

    void materials(const GScene& scene);
    void meshes(const GScene& scene);
    void cameras(const GScene& scene);
    void lights(const GScene& scene);
    void pointer_channels(const GScene& scene);
    void skins(const GScene& scene);
    void save(const std::string& path);
};

void Writer::materials(const GScene& scene) {
    json materials = json::array(), textures = json::array(), images = json::array();
    bool uses_strength = false;
    for (const auto& m : scene.materials) {
        json jm = {{"name", m.name},
                   {"pbrMetallicRoughness", {{"baseColorFactor", {m.rho.x, m.rho.y, m.rho.z, 1.0}}, {"metallicFactor", 0.0}}},
                   {"emissiveFactor", {m.emissive.x, m.emissive.y, m.emissive.z}},
                   {"doubleSided", m.double_sided}};
        if (!m.texture_uri.empty()) {
            jm["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", textures.size()}};
            textures.push_back({{"source", images.size()}, {"sampler", 0}});
            images.push_back({{"uri", m.texture_uri}});
        }
        if (m.strength != 1.0f) {
            jm["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = m.strength;
            uses_strength = true;
        }
        materials.push_back(jm);
    }
    if (uses_strength) doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    doc["materials"] = materials;
    if (!textures.empty()) {
        doc["textures"] = textures;
        doc["images"] = images;
        doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};  // CLAMP_TO_EDGE
    }
}

void Writer::meshes(const GScene& scene) {
    json meshes = json::array();
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
        const auto& m = scene.meshes[i];
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (auto p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        int pa = blob.add(m.positions.data(), m.positions.size() * 12, 5126, m.positions.size(), "VEC3",
                          {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}});
        int ia = blob.add(m.indices.data(), m.indices.size() * 4, 5125, m.indices.size(), "SCALAR");
        json attributes = {{"POSITION", pa}};
        if (!m.texcoords.empty())
            attributes["TEXCOORD_0"] = blob.add(m.texcoords.data(), m.texcoords.size() * 8, 5126, m.texcoords.size(), "VEC2");
        json primitive = {{"attributes", attributes}, {"indices", ia}, {"material", m.material}};
        for (const auto& target : m.morph_targets)
            primitive["targets"].push_back(
                {{"POSITION", blob.add(target.data(), target.size() * 12, 5126, target.size(), "VEC3")}});
        meshes.push_back({{"name", m.name}, {"primitives", {primitive}}});
        json node = {{"name", m.name}, {"mesh", i}};
        if (!m.joint1_weight.empty()) {  // its joints follow the other nodes (skins)
            node["skin"] = skinned.size();
            skinned.push_back(i);
        }
        if (!m.weight_times.empty()) {
            int ta = blob.times(m.weight_times);
            int va = blob.add(m.weight_keys.data(), m.weight_keys.size() * 4, 5126, m.weight_keys.size(), "SCALAR");
            channel(ta, va, "LINEAR", {{"node", i}, {"path", "weights"}});
        }
        if (m.translation != glm::vec3(0.0f)) node["translation"] = {m.translation.x, m.translation.y, m.translation.z};
        if (m.scale != glm::vec3(1.0f)) node["scale"] = {m.scale.x, m.scale.y, m.scale.z};
        nodes.push_back(node);
        roots.push_back(i);
        if (!m.key_times.empty() && m.joint1_weight.empty())  // (a skinned mesh's joint carries them)
            translation_keys(i, m.key_times, m.key_translations, m.interpolation);
    }
    doc["meshes"] = meshes;
}

void Writer::cameras(const GScene& scene) {
    json cameras = json::array();
    for (std::size_t c = 0; c < scene.cameras.size(); ++c) {
        const auto& cam = scene.cameras[c];
        json persp = {{"yfov", cam.yfov}, {"znear", 0.01}};
        if (cam.aspect > 0.0f) persp["aspectRatio"] = cam.aspect;
        cameras.push_back({{"name", cam.name}, {"type", "perspective"}, {"perspective", persp}});
        const std::size_t node_index = nodes.size();
        nodes.push_back({{"name", cam.name},
                         {"camera", c},
                         {"translation", {cam.translation.x, cam.translation.y, cam.translation.z}},
                         {"rotation", {cam.rotation.x, cam.rotation.y, cam.rotation.z, cam.rotation.w}}});
        roots.push_back(node_index);
        if (!cam.key_times.empty()) translation_keys(node_index, cam.key_times, cam.key_translations);
    }
    if (!cameras.empty()) doc["cameras"] = cameras;
}

void Writer::lights(const GScene& scene) {
    json lights = json::array();
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
        const auto& gl = scene.lights[l];
        json light = {{"name", gl.name}, {"type", gl.type}, {"color", {gl.color.x, gl.color.y, gl.color.z}},
                      {"intensity", gl.intensity}};
        if (gl.type == "spot") light["spot"] = {{"innerConeAngle", gl.inner_cone}, {"outerConeAngle", gl.outer_cone}};
        lights.push_back(light);
        const std::size_t node_index = nodes.size();
        nodes.push_back({{"name", gl.name},
                         {"translation", {gl.translation.x, gl.translation.y, gl.translation.z}},
                         {"rotation", {gl.rotation.x, gl.rotation.y, gl.rotation.z, gl.rotation.w}},
                         {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}});
        roots.push_back(node_index);
        if (!gl.key_times.empty()) translation_keys(node_index, gl.key_times, gl.key_translations);
    }
    pointer_channels(scene);  // (KHR_animation_pointer is listed before KHR_lights_punctual)
    if (!lights.empty()) {
        doc["extensions"]["KHR_lights_punctual"]["lights"] = lights;
        use("KHR_lights_punctual");
    }
}

// The scene's KHR_animation_pointer channels, and its lights' animated intensities.
void Writer::pointer_channels(const GScene& scene) {
    std::vector<GPointerChannel> pointers = scene.pointer_channels;
    std::vector<std::string> interpolation;
    for (const auto& pc : pointers) interpolation.push_back(pc.interpolation);
    for (std::size_t l = 0; l < scene.lights.size(); ++l)
        if (!scene.lights[l].intensity_times.empty()) {
            pointers.push_back({"/extensions/KHR_lights_punctual/lights/" + std::to_string(l) + "/intensity",
                                scene.lights[l].intensity_times, scene.lights[l].intensity_keys, "SCALAR"});
            interpolation.push_back(scene.lights[l].intensity_interpolation);
        }
    for (std::size_t k = 0; k < pointers.size(); ++k) {
        const auto& pc = pointers[k];
        int ta = blob.times(pc.times);
        const std::size_t comps = pc.type == "VEC4" ? 4 : pc.type == "VEC3" ? 3 : 1;
        int va = blob.add(pc.values.data(), pc.values.size() * 4, 5126, pc.values.size() / comps, pc.type.c_str());
        channel(ta, va, interpolation[k],
                {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", pc.pointer}}}}}});
    }
    if (!pointers.empty()) use("KHR_animation_pointer");
}

// Two joints a skinned mesh: the root where the node stands (its translation keys), the tail at
// the bend pivot turning about z.
void Writer::skins(const GScene& scene) {
    json skins = json::array();
    for (std::size_t i : skinned) {
        const GMesh& m = scene.meshes[i];
        const std::size_t root = nodes.size(), tail = root + 1;
        nodes.push_back({{"name", m.name + "_root"}, {"children", {tail}},
                         {"translation", {m.translation.x, m.translation.y, m.translation.z}}});
        nodes.push_back({{"name", m.name + "_tail"}, {"translation", {m.bend_pivot.x, m.bend_pivot.y, m.bend_pivot.z}}});
        roots.push_back(root);
        // bind pose: the root at the mesh's origin, the tail at the pivot
        const float ibm[32] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                               1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -m.bend_pivot.x, -m.bend_pivot.y, -m.bend_pivot.z, 1};
        skins.push_back({{"joints", {root, tail}}, {"inverseBindMatrices", blob.add(ibm, sizeof ibm, 5126, 2, "MAT4")}});
        std::vector<std::uint16_t> joints;
        std::vector<float> weights;
        for (float w : m.joint1_weight) {
            joints.insert(joints.end(), {0, 1, 0, 0});
            weights.insert(weights.end(), {1.0f - w, w, 0.0f, 0.0f});
        }
        json& attributes = doc["meshes"][i]["primitives"][0]["attributes"];
        attributes["JOINTS_0"] = blob.add(joints.data(), joints.size() * 2, 5123, m.joint1_weight.size(), "VEC4");
        attributes["WEIGHTS_0"] = blob.add(weights.data(), weights.size() * 4, 5126, m.joint1_weight.size(), "VEC4");
        std::vector<float> turns;
        for (float a : m.bend_angles) turns.insert(turns.end(), {0.0f, 0.0f, std::sin(0.5f * a), std::cos(0.5f * a)});
        const int ta = blob.times(m.key_times);
        const int tr = blob.add(m.key_translations.data(), m.key_translations.size() * 12, 5126,
                                m.key_translations.size(), "VEC3");
        const int rr = blob.add(turns.data(), turns.size() * 4, 5126, m.bend_angles.size(), "VEC4");
        channel(ta, tr, "LINEAR", {{"node", root}, {"path", "translation"}});
        channel(ta, rr, "LINEAR", {{"node", tail}, {"path", "rotation"}});
    }
    if (!skins.empty()) doc["skins"] = skins;
}

void Writer::save(const std::string& path) {
    doc["nodes"] = nodes;
    doc["scenes"] = {{{"nodes", roots}}};
    doc["scene"] = 0;
    if (!channels.empty()) doc["animations"] = {{{"name", "motion"}, {"channels", channels}, {"samplers", samplers}}};
    doc["accessors"] = blob.accessors;
    doc["bufferViews"] = blob.views;
    const bool glb = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
    if (!glb) {
        doc["buffers"] = {{{"byteLength", blob.bytes.size()},
                           {"uri", "data:application/octet-stream;base64," + base64(blob.bytes)}}};
        std::ofstream out(path);
        if (!out) throw std::runtime_error("cannot write " + path);
        out << doc.dump(1) << "\n";
        return;
    }
    // binary glTF: header, JSON chunk, BIN chunk, each padded to 4 bytes
    doc["buffers"] = {{{"byteLength", blob.bytes.size()}}};
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    std::vector<unsigned char> bin = blob.bytes;
    while (bin.size() % 4) bin.push_back(0);
    auto u32 = [](std::ofstream& o, std::uint32_t v) { o.write(reinterpret_cast<const char*>(&v), 4); };
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path);
    out.write("glTF", 4);
    u32(out, 2);
    u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(out, static_cast<std::uint32_t>(text.size()));
    out.write("JSON", 4);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    u32(out, static_cast<std::uint32_t>(bin.size()));
    out.write("BIN\0", 4);
    out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
}

}  // namespace

void write_gltf(const GScene& scene, const std::string& path) {
    Writer w;
    w.doc["asset"] = {{"version", "2.0"}, {"generator", "mflm test_scenes"}};
    w.materials(scene);
    w.meshes(scene);
    w.cameras(scene);
    w.lights(scene);  // (and the pointer channels)
    w.skins(scene);
    w.save(path);
}

}  // namespace mflm::testing
