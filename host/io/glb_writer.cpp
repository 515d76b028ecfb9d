// glb_writer.cpp — views and accessors appended to one buffer; the two chunks laid out as the
// glTF 2.0 binary format says (little-endian, 4-byte aligned).
#include "io/glb_writer.h"

#include <cstring>

#include "util/error.h"

namespace mflm {
namespace {

std::size_t component_bytes(int component) {
    switch (component) {
        case 5121: return 1;
        case 5123: return 2;
        case 5125:
        case 5126: return 4;
    }
    throw InternalError("glb: an unknown component type");
}

std::size_t components(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT4") return 16;
    throw InternalError("glb: an unknown accessor type " + type);
}

void put_u32(std::vector<unsigned char>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
}

}  // namespace

GlbWriter::GlbWriter() {
    doc_["asset"] = {{"version", "2.0"}};
    doc_["bufferViews"] = nlohmann::json::array();
    doc_["accessors"] = nlohmann::json::array();
}

int GlbWriter::add_accessor(const void* data, std::size_t count, int component, const char* type, int target,
                            const nlohmann::json& min, const nlohmann::json& max) {
    const std::size_t bytes = count * components(type) * component_bytes(component);
    while (bin_.size() % 4) bin_.push_back(0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target) view["target"] = target;
    bin_.resize(bin_.size() + bytes);
    std::memcpy(bin_.data() + bin_.size() - bytes, data, bytes);
    doc_["bufferViews"].push_back(view);
    nlohmann::json acc = {{"bufferView", doc_["bufferViews"].size() - 1},
                          {"componentType", component}, {"count", count}, {"type", type}};
    if (!min.is_null()) acc["min"] = min;
    if (!max.is_null()) acc["max"] = max;
    doc_["accessors"].push_back(acc);
    return int(doc_["accessors"].size()) - 1;
}

void GlbWriter::use_extension(const char* name) {
    nlohmann::json& used = doc_["extensionsUsed"];
    for (const auto& e : used)
        if (e == name) return;
    used.push_back(name);
}

std::vector<unsigned char> GlbWriter::bytes() const {
    nlohmann::json doc = doc_;
    std::vector<unsigned char> bin = bin_;
    while (bin.size() % 4) bin.push_back(0);
    if (!bin.empty()) doc["buffers"] = {{{"byteLength", bin.size()}}};
    for (const char* list : {"bufferViews", "accessors"})  // glTF wants no empty arrays
        if (doc[list].empty()) doc.erase(list);
    // names from a file that are not UTF-8 are written with U+FFFD, not refused
    std::string json = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    while (json.size() % 4) json.push_back(' ');
    std::vector<unsigned char> out;
    const std::size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
    if (total >= 0xffffffffull)
        throw InputError("a .glb of " + std::to_string(total >> 20) + " MiB: over the 4 GiB a glTF binary can hold");
    out.reserve(total);
    put_u32(out, 0x46546C67u);  // "glTF"
    put_u32(out, 2);
    put_u32(out, std::uint32_t(total));
    put_u32(out, std::uint32_t(json.size()));
    put_u32(out, 0x4E4F534Au);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    if (!bin.empty()) {
        put_u32(out, std::uint32_t(bin.size()));
        put_u32(out, 0x004E4942u);  // "BIN"
        out.insert(out.end(), bin.begin(), bin.end());
    }
    return out;
}

}  // namespace mflm
