// gltf_doc.h — glTF documents assembled in memory by tests and written as .gltf or .glb.
#pragma once
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_util.h"

namespace mflm::testing {

// A glTF document assembled in memory: buffer 0 (a base64 data URI, or a .glb's BIN chunk) and
// any further buffers the test declares, views and accessors added as the test needs them.
struct Doc {
    nlohmann::json j = {{"asset", {{"version", "2.0"}}}};
    std::vector<unsigned char> bin;
    std::vector<nlohmann::json> more_buffers;  // buffers 1, 2, ... as given

    template <class T>
    int view(const std::vector<T>& v) {
        while (bin.size() % 4) bin.push_back(0);
        const std::size_t at = bin.size();
        bin.resize(at + v.size() * sizeof(T));
        std::memcpy(bin.data() + at, v.data(), v.size() * sizeof(T));
        j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", v.size() * sizeof(T)}});
        return int(j["bufferViews"].size()) - 1;
    }
    int accessor(nlohmann::json a) {
        j["accessors"].push_back(std::move(a));
        return int(j["accessors"].size()) - 1;
    }
    int positions(const std::vector<float>& xyz) {
        return accessor({{"bufferView", view(xyz)}, {"componentType", 5126}, {"count", xyz.size() / 3},
                         {"type", "VEC3"}});
    }
    // a mesh of one primitive over the given POSITION accessor, triangles 0 1 2 (3 4 5 ...)
    int mesh(int pos, nlohmann::json extra = nlohmann::json::object()) {
        nlohmann::json prim = {{"attributes", {{"POSITION", pos}}}};
        prim.update(extra);
        j["meshes"].push_back({{"primitives", nlohmann::json::array({prim})}});
        return int(j["meshes"].size()) - 1;
    }
    int node(nlohmann::json n) {
        j["nodes"].push_back(std::move(n));
        return int(j["nodes"].size()) - 1;
    }
    // the same as a .glb: the buffer is the BIN chunk
    std::string write_glb(const std::string& name) {
        nlohmann::json doc = j;
        std::vector<unsigned char> b = bin;
        while (b.size() % 4) b.push_back(0);
        doc["buffers"] = nlohmann::json::array({{{"byteLength", b.size()}}});
        for (const nlohmann::json& m : more_buffers) doc["buffers"].push_back(m);
        std::string text = doc.dump();
        while (text.size() % 4) text.push_back(' ');
        std::vector<unsigned char> out;
        auto u32 = [&](std::uint32_t v) {
            for (int k = 0; k < 4; ++k) out.push_back(static_cast<unsigned char>(v >> (8 * k)));
        };
        u32(0x46546C67u);  // "glTF"
        u32(2);
        u32(std::uint32_t(12 + 8 + text.size() + 8 + b.size()));
        u32(std::uint32_t(text.size()));
        u32(0x4E4F534Au);  // "JSON"
        out.insert(out.end(), text.begin(), text.end());
        u32(std::uint32_t(b.size()));
        u32(0x004E4942u);  // "BIN"
        out.insert(out.end(), b.begin(), b.end());
        const std::string p = temp_path(name);
        std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(out.data()),
                                                 std::streamsize(out.size()));
        return p;
    }
    std::string write(const std::string& name) {
        static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        std::string enc;
        for (std::size_t i = 0; i < bin.size(); i += 3) {
            const std::uint32_t v = (std::uint32_t(bin[i]) << 16) |
                                    (i + 1 < bin.size() ? std::uint32_t(bin[i + 1]) << 8 : 0) |
                                    (i + 2 < bin.size() ? bin[i + 2] : 0);
            enc += b64[(v >> 18) & 63];
            enc += b64[(v >> 12) & 63];
            enc += i + 1 < bin.size() ? b64[(v >> 6) & 63] : '=';
            enc += i + 2 < bin.size() ? b64[v & 63] : '=';
        }
        j["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()},
                                     {"uri", "data:application/octet-stream;base64," + enc}}});
        for (const nlohmann::json& m : more_buffers) j["buffers"].push_back(m);
        const std::string p = temp_path(name);
        std::ofstream(p) << j.dump();
        return p;
    }
};

}  // namespace mflm::testing
