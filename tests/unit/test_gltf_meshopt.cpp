// test_gltf_meshopt.cpp — EXT_meshopt_compression: views compressed by meshoptimizer's own
// encoders (attributes, triangles, index sequences; exponential and quaternion filters) read as
// the same scene as the uncompressed file, as .gltf and .glb, with the fallback buffer empty or
// holding stale bytes; what the extension's spec forbids is refused by name.
#include <gtest/gtest.h>

#include <cstring>
#include <meshoptimizer.h>

#include "scene/gltf_scene.h"
#include "support/gltf_doc.h"
#include "util/error.h"

using namespace mflm;
using namespace mflm::testing;
using nlohmann::json;

namespace {

constexpr const char* kExt = "EXT_meshopt_compression";

template <class T>
std::vector<unsigned char> bytes_of(const std::vector<T>& v) {
    std::vector<unsigned char> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

// A document whose buffer 0 holds compressed streams and whose buffer 1 is the fallback the
// compressed views decode into.
struct MeshoptDoc {
    Doc d;
    std::size_t fallback_size = 0;

    // `encoded` in buffer 0; a view of count x stride bytes in buffer 1 that it decodes to
    int view(const std::vector<unsigned char>& encoded, std::size_t stride, std::size_t count,
             const std::string& mode, const std::string& filter = "NONE") {
        const int v = d.view(encoded);
        json& bv = d.j["bufferViews"][std::size_t(v)];
        json ext = {{"buffer", 0}, {"byteOffset", bv["byteOffset"]}, {"byteLength", encoded.size()},
                    {"byteStride", stride}, {"count", count}, {"mode", mode}};
        if (filter != "NONE") ext["filter"] = filter;
        while (fallback_size % 4) ++fallback_size;
        bv = {{"buffer", 1}, {"byteOffset", fallback_size}, {"byteLength", count * stride},
              {"extensions", {{kExt, ext}}}};
        fallback_size += count * stride;
        return v;
    }
    int attributes(const std::vector<unsigned char>& raw, std::size_t stride,
                   const std::string& filter = "NONE") {
        const std::size_t count = raw.size() / stride;
        std::vector<unsigned char> enc(meshopt_encodeVertexBufferBound(count, stride));
        enc.resize(meshopt_encodeVertexBuffer(enc.data(), enc.size(), raw.data(), count, stride));
        return view(enc, stride, count, "ATTRIBUTES", filter);
    }
    int triangles(const std::vector<unsigned>& idx, std::size_t stride) {
        std::vector<unsigned char> enc(meshopt_encodeIndexBufferBound(idx.size(), 64));
        enc.resize(meshopt_encodeIndexBuffer(enc.data(), enc.size(), idx.data(), idx.size()));
        return view(enc, stride, idx.size(), "TRIANGLES");
    }
    int sequence(const std::vector<unsigned>& idx, std::size_t stride) {
        std::vector<unsigned char> enc(meshopt_encodeIndexSequenceBound(idx.size(), 64));
        enc.resize(meshopt_encodeIndexSequence(enc.data(), enc.size(), idx.data(), idx.size()));
        return view(enc, stride, idx.size(), "INDICES");
    }
    // buffer 1 as the file's writer left it: no data (the extension required), or `stale` bytes
    void fallback(bool with_stale_bytes) {
        json b = {{"byteLength", fallback_size}, {"extensions", {{kExt, {{"fallback", true}}}}}};
        if (with_stale_bytes) {
            std::string zeros;
            for (std::size_t i = 0; i < fallback_size; i += 3) zeros += "AAAA";  // base64 zero bytes
            if (fallback_size % 3 == 1) zeros.replace(zeros.size() - 2, 2, "==");
            if (fallback_size % 3 == 2) zeros.replace(zeros.size() - 1, 1, "=");
            b["uri"] = "data:application/octet-stream;base64," + zeros;
        }
        d.more_buffers = {b};
        d.j["extensionsUsed"] = {kExt};
        if (with_stale_bytes) d.j.erase("extensionsRequired");
        else d.j["extensionsRequired"] = {kExt};
    }
};

// Two quads (a 2 x 1 and a 1 x 1) and a node turning a quarter about z over one second.
const std::vector<float> kQuadA = {0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0};
const std::vector<float> kQuadB = {0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
const std::vector<unsigned> kQuadIdx = {0, 1, 2, 0, 2, 3};
const std::vector<float> kTimes = {0.0f, 0.5f, 1.0f};
const std::vector<float> kTurn = {0, 0, 0, 1, 0, 0, 0.38268343f, 0.92387953f, 0, 0, 0.70710678f, 0.70710678f};

// Everything but the views: accessors over views 0..5 (positions A, indices A, positions B,
// indices B, times, rotations), meshes, nodes, the animation.
void describe(Doc& d, int uint_type_b, bool rotations_normalized) {
    d.accessor({{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}});
    d.accessor({{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}});
    d.accessor({{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}});
    d.accessor({{"bufferView", 3}, {"componentType", uint_type_b}, {"count", 6}, {"type", "SCALAR"}});
    d.accessor({{"bufferView", 4}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"},
                {"min", {0.0}}, {"max", {1.0}}});
    json rot = {{"bufferView", 5}, {"componentType", rotations_normalized ? 5122 : 5126}, {"count", 3},
                {"type", "VEC4"}};
    if (rotations_normalized) rot["normalized"] = true;
    d.accessor(rot);
    d.j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}},
                     {{"primitives", {{{"attributes", {{"POSITION", 2}}}, {"indices", 3}}}}}};
    d.node({{"mesh", 0}});
    d.node({{"mesh", 1}});
    d.j["scenes"] = {{{"nodes", {0, 1}}}};
    const json sampler = {{"input", 4}, {"output", 5}};
    const json channel = {{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}};
    d.j["animations"] = json::array({{{"samplers", json::array({sampler})},
                                      {"channels", json::array({channel})}}});
}

Doc plain_doc() {
    Doc d;
    std::vector<std::uint16_t> idx16(kQuadIdx.begin(), kQuadIdx.end());
    d.view(kQuadA);
    d.view(idx16);
    d.view(kQuadB);
    d.view(kQuadIdx);
    d.view(kTimes);
    d.view(kTurn);
    describe(d, 5125, false);
    return d;
}

// The same scene compressed: positions A through the exponential filter, rotations through
// the quaternion filter (16-bit normalized), indices as triangles (16-bit) and as a sequence.
MeshoptDoc compressed_doc() {
    MeshoptDoc m;
    std::vector<unsigned char> exp(kQuadA.size() * 4);
    meshopt_encodeFilterExp(exp.data(), 4, 12, 24, kQuadA.data());
    m.attributes(exp, 12, "EXPONENTIAL");
    m.triangles(kQuadIdx, 2);
    m.attributes(bytes_of(kQuadB), 12);
    m.sequence(kQuadIdx, 4);
    m.attributes(bytes_of(kTimes), 4);
    std::vector<unsigned char> quat(3 * 8);
    meshopt_encodeFilterQuat(quat.data(), 3, 8, 16, kTurn.data());
    m.attributes(quat, 8, "QUATERNION");
    describe(m.d, 5125, true);
    return m;
}

void expect_same_scene(const Scene& a, const Scene& b) {
    ASSERT_EQ(a.meshes.size(), b.meshes.size());
    for (std::size_t k = 0; k < a.meshes.size(); ++k) {
        const Primitive& p = a.meshes[k].primitives.at(0);
        const Primitive& q = b.meshes[k].primitives.at(0);
        EXPECT_EQ(p.indices, q.indices);
        ASSERT_EQ(p.positions.size(), q.positions.size());
        for (std::size_t i = 0; i < p.positions.size(); ++i)
            EXPECT_LT(glm::length(p.positions[i] - q.positions[i]), 1e-6f) << "mesh " << k << " vertex " << i;
    }
    for (float t : {0.0f, 0.25f, 0.5f, 0.8f, 1.0f}) {
        const auto wa = a.world_matrices(t), wb = b.world_matrices(t);
        ASSERT_EQ(wa.size(), wb.size());
        for (std::size_t n = 0; n < wa.size(); ++n)
            for (int c = 0; c < 4; ++c)
                EXPECT_LT(glm::length(wa[n][c] - wb[n][c]), 1e-4f) << "node " << n << " at " << t;
    }
}

}  // namespace

TEST(GltfMeshopt, CompressedViewsReadAsTheUncompressedFile) {
    const Scene reference = load_gltf_scene(plain_doc().write("mo_plain.gltf"));
    ASSERT_EQ(reference.channels.size(), 1u);
    MeshoptDoc m = compressed_doc();
    m.fallback(false);  // required, the fallback holds nothing: as gltfpack -cc writes it
    expect_same_scene(load_gltf_scene(m.d.write("mo_required.gltf")), reference);
    expect_same_scene(load_gltf_scene(m.d.write_glb("mo_required.glb")), reference);
    m.fallback(true);  // only used, the fallback holds zeros: decoded all the same
    std::vector<std::string> warnings;
    expect_same_scene(load_gltf_scene(m.d.write("mo_used.gltf"), &warnings), reference);
    for (const auto& w : warnings) EXPECT_EQ(w.find(kExt), std::string::npos) << w;
}

TEST(GltfMeshopt, CorruptStreamsAndForbiddenLayoutsAreRefused) {
    auto refused = [](MeshoptDoc m, const std::string& name, const std::string& words) {
        m.fallback(false);
        try {
            load_gltf_scene(m.d.write(name));
            ADD_FAILURE() << name << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    {  // a stream whose header byte is gone
        MeshoptDoc m = compressed_doc();
        m.d.bin[m.d.j["bufferViews"][2]["extensions"][kExt]["byteOffset"].get<std::size_t>()] = 0;
        refused(m, "mo_corrupt.gltf", "does not decode");
    }
    {  // an attribute stride that is not a multiple of 4
        MeshoptDoc m = compressed_doc();
        m.d.j["bufferViews"][2]["extensions"][kExt]["byteStride"] = 6;
        refused(m, "mo_stride.gltf", "multiple of 4");
    }
    {  // the decoded size differs from the view's
        MeshoptDoc m = compressed_doc();
        m.d.j["bufferViews"][4]["extensions"][kExt]["count"] = 4;
        refused(m, "mo_count.gltf", "byteLength");
    }
    {  // compressed bytes past the end of their buffer
        MeshoptDoc m = compressed_doc();
        m.d.j["bufferViews"][0]["extensions"][kExt]["byteLength"] = 1 << 20;
        refused(m, "mo_past.gltf", "runs past");
    }
    {  // a view reading the empty fallback uncompressed
        MeshoptDoc m = compressed_doc();
        m.d.j["bufferViews"][3].erase("extensions");
        refused(m, "mo_uncompressed.gltf", "holds no data");
    }
    {  // a fallback declared smaller than the views it holds
        MeshoptDoc m = compressed_doc();
        m.fallback_size = 8;
        refused(m, "mo_small.gltf", "byteLength");
    }
}
