// gltf_prepass.cpp — a Draco primitive's indices accessor without a buffer view is dropped from
// the primitive (tinygltf 2.7 refuses it; the decoder takes the indices from the Draco stream).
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

std::vector<unsigned char> gltf_prepass(const std::vector<unsigned char>& bytes, bool binary,
                                        const std::string& path) {
    static const char kDraco[] = "KHR_draco_mesh_compression";
    if (std::search(bytes.begin(), bytes.end(), kDraco, kDraco + sizeof kDraco - 1) == bytes.end())
        return bytes;
    if (!binary) {
        json doc = json::parse(bytes.begin(), bytes.end(), nullptr, false);
        if (doc.is_discarded() || !drop_draco_indices(doc)) return bytes;  // tinygltf says why
        const std::string text = doc.dump();
        return std::vector<unsigned char>(text.begin(), text.end());
    }
    // .glb: header (magic, version, length), then chunks (length, type, data); JSON first
    if (bytes.size() < 20 || u32_at(bytes, 12) > bytes.size() - 20 || u32_at(bytes, 16) != 0x4E4F534Au)
        return bytes;  // tinygltf refuses it with its own words
    const std::size_t json_len = u32_at(bytes, 12);
    json doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + std::ptrdiff_t(json_len), nullptr, false);
    if (doc.is_discarded() || !drop_draco_indices(doc)) return bytes;
    std::string text = doc.dump();
    while (text.size() % 4) text.push_back(' ');
    const std::size_t rest = 20 + json_len;  // the chunks after the JSON one, as they are
    std::vector<unsigned char> out(bytes.begin(), bytes.begin() + 8);
    const std::size_t total = 20 + text.size() + (bytes.size() - rest);
    if (total > 0xffffffffu) throw InputError(path + ": the scene file is over 4 GiB");
    put_u32(out, static_cast<std::uint32_t>(total));
    put_u32(out, static_cast<std::uint32_t>(text.size()));
    put_u32(out, 0x4E4F534Au);
    out.insert(out.end(), text.begin(), text.end());
    out.insert(out.end(), bytes.begin() + std::ptrdiff_t(rest), bytes.end());
    return out;
}

}  // namespace mflm
