// gltf_prepass.cpp — a Draco primitive's indices accessor without a buffer view is dropped from
// the primitive; an EXT_meshopt_compression fallback buffer without data gets a one-byte stand-in;
// a KHR_animation_pointer channel gets node 0.
#include "scene/gltf_prepass.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "util/error.h"

namespace mflm {
namespace {

using nlohmann::json;

// true when the document was changed
bool drop_draco_indices(json& doc) {
    bool changed = false;
    if (!doc.contains("meshes") || !doc["meshes"].is_array() || !doc.contains("accessors") ||
        !doc["accessors"].is_array())
        return false;
    const json& accessors = doc["accessors"];
    for (auto& mesh : doc["meshes"]) {
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
        for (auto& prim : mesh["primitives"]) {
            if (!prim.is_object() || !prim.contains("indices") || !prim["indices"].is_number_integer())
                continue;
            const auto ext = prim.find("extensions");
            if (ext == prim.end() || !ext->is_object() || !ext->contains("KHR_draco_mesh_compression"))
                continue;
            const auto i = prim["indices"].get<long long>();
            if (i < 0 || std::size_t(i) >= accessors.size()) continue;  // tinygltf names it
            const json& acc = accessors[std::size_t(i)];
            if (acc.is_object() && !acc.contains("bufferView")) {
                prim.erase("indices");
                changed = true;
            }
        }
    }
    return changed;
}

// A buffer without a uri (other than a .glb's first, which is the BIN chunk) can only be an
// EXT_meshopt_compression fallback: tinygltf refuses it, so it reads one zero byte instead.
bool stand_in_fallback_buffers(json& doc, bool binary, std::vector<PlaceholderBuffer>& out) {
    if (!doc.contains("buffers") || !doc["buffers"].is_array()) return false;
    bool changed = false;
    auto& buffers = doc["buffers"];
    for (std::size_t i = 0; i < buffers.size(); ++i) {
        json& b = buffers[i];
        if (!b.is_object() || b.contains("uri") || (binary && i == 0)) continue;
        if (!b.contains("byteLength") || !b["byteLength"].is_number_unsigned()) continue;
        out.push_back({i, b["byteLength"].get<std::size_t>()});
        b["byteLength"] = 1;
        b["uri"] = "data:application/octet-stream;base64,AA==";
        changed = true;
    }
    return changed;
}

// KHR_animation_pointer channels name their target by a pointer, not a node, which tinygltf 2.7
// requires: they get node 0 (read_animations reads the pointer and ignores the node).
bool give_pointer_channels_a_node(json& doc) {
    bool changed = false;
    if (!doc.is_object() || !doc.contains("animations") || !doc["animations"].is_array()) return false;
    for (json& a : doc["animations"]) {
        if (!a.is_object() || !a.contains("channels") || !a["channels"].is_array()) continue;
        for (json& c : a["channels"]) {
            if (!c.is_object() || !c.contains("target") || !c["target"].is_object()) continue;
            json& t = c["target"];
            if (!t.contains("node") && t.contains("path") && t["path"].is_string() && t["path"] == "pointer") {
                t["node"] = 0;
                changed = true;
            }
        }
    }
    return changed;
}

std::uint32_t u32_at(const std::vector<unsigned char>& b, std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

void put_u32(std::vector<unsigned char>& b, std::uint32_t v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    b.insert(b.end(), p, p + 4);
}

}  // namespace

PrepassedGltf gltf_prepass(const std::vector<unsigned char>& bytes, bool binary,
                           const std::string& path) {
    auto mentions = [&](const char* name) {
        const std::size_t n = std::strlen(name);
        return std::search(bytes.begin(), bytes.end(), name, name + n) != bytes.end();
    };
    const bool draco = mentions("KHR_draco_mesh_compression");
    const bool meshopt = mentions("EXT_meshopt_compression");
    const bool pointer = mentions("KHR_animation_pointer");
    PrepassedGltf out;
    auto rewrite = [&](json& doc) {  // true when the document was changed
        const bool a = draco && drop_draco_indices(doc);
        const bool b = meshopt && stand_in_fallback_buffers(doc, binary, out.placeholders);
        const bool c = pointer && give_pointer_channels_a_node(doc);
        return a || b || c;
    };
    if (!draco && !meshopt && !pointer) {
        out.bytes = bytes;
        return out;
    }
    if (!binary) {
        json doc = json::parse(bytes.begin(), bytes.end(), nullptr, false);
        if (doc.is_discarded() || !rewrite(doc)) {  // tinygltf says why
            out.bytes = bytes;
            return out;
        }
        const std::string text = doc.dump();
        out.bytes.assign(text.begin(), text.end());
        return out;
    }
    // .glb: header (magic, version, length), then chunks (length, type, data); JSON first
    if (bytes.size() < 20 || u32_at(bytes, 12) > bytes.size() - 20 || u32_at(bytes, 16) != 0x4E4F534Au) {
        out.bytes = bytes;  // tinygltf refuses it with its own words
        return out;
    }
    const std::size_t json_len = u32_at(bytes, 12);
    json doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + std::ptrdiff_t(json_len), nullptr, false);
    if (doc.is_discarded() || !rewrite(doc)) {
        out.bytes = bytes;
        return out;
    }
    std::string text = doc.dump();
    while (text.size() % 4) text.push_back(' ');
    const std::size_t rest = 20 + json_len;  // the chunks after the JSON one, as they are
    std::vector<unsigned char>& glb = out.bytes;
    glb.assign(bytes.begin(), bytes.begin() + 8);
    const std::size_t total = 20 + text.size() + (bytes.size() - rest);
    if (total > 0xffffffffu) throw InputError(path + ": the scene file is over 4 GiB");
    put_u32(glb, static_cast<std::uint32_t>(total));
    put_u32(glb, static_cast<std::uint32_t>(text.size()));
    put_u32(glb, 0x4E4F534Au);
    glb.insert(glb.end(), text.begin(), text.end());
    glb.insert(glb.end(), bytes.begin() + std::ptrdiff_t(rest), bytes.end());
    return out;
}

}  // namespace mflm
