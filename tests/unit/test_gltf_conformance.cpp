// test_gltf_conformance.cpp — glTF as real exporters write it: required extensions refused,
// used ones warned about, the default scene (and --scene) only, morph targets at their weights,
// sparse and quantized accessors, the metallic workflow's diffuse part, and a scene without light.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/patch_scene.h"
#include "scene/gltf_scene.h"
#include "support/gltf_doc.h"
#include "support/test_util.h"
#include "util/error.h"

using namespace mflm;
using namespace mflm::testing;
using nlohmann::json;

namespace {

double mesh_area(const Scene& s, int node) {
    double a = 0.0;
    const auto& prim = s.meshes[std::size_t(s.nodes[std::size_t(node)].mesh)].primitives[0];
    for (std::size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
        const glm::vec3 p0 = prim.positions[prim.indices[k]], p1 = prim.positions[prim.indices[k + 1]],
                        p2 = prim.positions[prim.indices[k + 2]];
        a += 0.5 * double(glm::length(glm::cross(p1 - p0, p2 - p0)));
    }
    return a;
}

const std::vector<float> kUnitTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};  // area 0.5

}  // namespace

TEST(GltfConformance, UnknownRequiredExtensionIsRefusedByName) {
    for (const char* ext : {"KHR_texture_basisu", "KHR_materials_variants",
                            "KHR_materials_pbrSpecularGlossiness"}) {
        Doc d;
        d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}});
        d.j["scenes"] = {{{"nodes", {0}}}};
        d.j["extensionsUsed"] = {ext};
        d.j["extensionsRequired"] = {ext};
        const std::string p = d.write("gc_required.gltf");
        try {
            load_gltf_scene(p);
            ADD_FAILURE() << ext << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(ext), std::string::npos) << e.what();
        }
    }
}

TEST(GltfConformance, UsedExtensionsWeIgnoreAreNamedOnce) {
    Doc d;
    d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}});
    d.j["scenes"] = {{{"nodes", {0}}}};
    d.j["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_mesh_quantization"};
    std::vector<std::string> warnings;
    load_gltf_scene(d.write("gc_used.gltf"), &warnings);
    int named = 0;
    for (const auto& w : warnings) {
        named += w.find("KHR_materials_clearcoat") != std::string::npos;
        EXPECT_EQ(w.find("KHR_mesh_quantization"), std::string::npos) << w;  // implemented
    }
    EXPECT_EQ(named, 1);
}

TEST(GltfConformance, ASkinWithoutJointsAttributesLeavesTheMeshAsItIs) {
    Doc d;
    const int joint = d.node({{"name", "bone"}, {"translation", {0, 3, 0}}});
    const int body = d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}, {"name", "body"}, {"skin", 0}});
    d.j["skins"] = {{{"joints", {joint}}}};
    d.j["scenes"] = {{{"nodes", {joint, body}}}};
    std::vector<std::string> warnings;
    const Scene scene = load_gltf_scene(d.write("gc_skin.gltf"), &warnings);
    EXPECT_EQ(scene.nodes[std::size_t(body)].skin, 0);
    const std::vector<glm::vec3> posed = scene.posed_positions(body, 0, 0.0f);
    ASSERT_EQ(posed.size(), scene.meshes[0].primitives[0].positions.size());
    for (std::size_t v = 0; v < posed.size(); ++v) EXPECT_EQ(posed[v], scene.meshes[0].primitives[0].positions[v]);
    EXPECT_TRUE(warnings.empty());
}

TEST(GltfConformance, OnlyTheDefaultOrChosenSceneIsLoaded) {
    Doc d;
    const int small = d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}, {"name", "small"}});
    const int big = d.node({{"mesh", d.mesh(d.positions({0, 0, 0, 2, 0, 0, 0, 2, 0}))}, {"name", "big"}});
    d.j["scenes"] = {{{"nodes", {small}}, {"name", "first"}}, {{"nodes", {big}}, {"name", "second"}}};
    d.j["scene"] = 1;
    const std::string p = d.write("gc_scenes.gltf");
    auto meshes_of = [](const Scene& s) {
        std::vector<std::string> out;
        for (const auto& n : s.nodes)
            if (n.mesh >= 0) out.push_back(n.name);
        return out;
    };
    EXPECT_EQ(meshes_of(load_gltf_scene(p)), std::vector<std::string>{"big"});
    EXPECT_EQ(meshes_of(load_gltf_scene(p, nullptr, "0")), std::vector<std::string>{"small"});
    EXPECT_EQ(meshes_of(load_gltf_scene(p, nullptr, "first")), std::vector<std::string>{"small"});
    EXPECT_THROW(load_gltf_scene(p, nullptr, "third"), InputError);
    // the patches follow: only the default scene's triangle is meshed
    Scene s = load_gltf_scene(p);
    PatchScene ps = prepare_patch_scene(s, default_frames(s, 24.0f), 0.5f);
    double area = 0.0;
    for (float a : ps.area) area += a;
    EXPECT_NEAR(area, 2.0, 1e-5);
}

TEST(GltfConformance, MorphTargetsApplyAtTheirDefaultWeights) {
    // SimpleMorph's make: a triangle of area 0.5 and two targets; at weights 0.5, 0.5 it has 0.75
    Doc d;
    const int base = d.positions({0, 0, 0, 1, 0, 0, 0.5f, 0.5f, 0});
    const int t0 = d.positions({0, 0, 0, 0, 0, 0, -1, 1, 0});
    const int t1 = d.positions({0, 0, 0, 0, 0, 0, 1, 1, 0});
    d.mesh(base, {{"targets", {{{"POSITION", t0}}, {{"POSITION", t1}}}}});
    d.j["meshes"][0]["weights"] = {0.5, 0.5};
    d.node({{"mesh", 0}});
    d.node({{"mesh", 0}, {"weights", {0.0, 0.0}}, {"translation", {3, 0, 0}}});  // its own weights
    d.j["scenes"] = {{{"nodes", {0, 1}}}};
    Scene s = load_gltf_scene(d.write("gc_morph.gltf"));
    EXPECT_NEAR(mesh_area(s, 0), 0.75, 1e-6);
    EXPECT_NEAR(mesh_area(s, 1), 0.25, 1e-6);  // the base triangle
}

TEST(GltfConformance, SparseAccessorsSubstituteTheirElements) {
    Doc d;
    // a unit square's two triangles, its corner 2 moved by a sparse substitution to (2, 2, 0)
    const int base = d.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    const std::vector<std::uint16_t> idx = {0, 1, 2, 0, 2, 3};
    const int ind = d.accessor({{"bufferView", d.view(idx)}, {"componentType", 5123}, {"count", 6},
                                {"type", "SCALAR"}});
    json& acc = d.j["accessors"][std::size_t(base)];
    acc["sparse"] = {{"count", 1},
                     {"indices", {{"bufferView", d.view(std::vector<std::uint16_t>{2, 0})},
                                  {"componentType", 5123}}},
                     {"values", {{"bufferView", d.view(std::vector<float>{2, 2, 0})}}}};
    d.mesh(base, {{"indices", ind}});
    d.node({{"mesh", 0}});
    // a sparse accessor with no buffer view: zeros but for its substitutions
    const int zeros = d.accessor(
        {{"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
         {"sparse", {{"count", 2},
                     {"indices", {{"bufferView", d.view(std::vector<std::uint16_t>{1, 2})},
                                  {"componentType", 5123}}},
                     {"values", {{"bufferView", d.view(std::vector<float>{4, 0, 0, 0, 4, 0})}}}}}});
    d.mesh(zeros);
    d.node({{"mesh", 1}});
    d.j["scenes"] = {{{"nodes", {0, 1}}}};
    Scene s = load_gltf_scene(d.write("gc_sparse.gltf"));
    EXPECT_NEAR(mesh_area(s, 0), 0.5 * 2 + 0.5 * 2, 1e-6);  // triangles (0,1,2') and (0,2',3)
    EXPECT_NEAR(mesh_area(s, 1), 8.0, 1e-6);
    // a substitution past the accessor's count is refused
    d.j["accessors"][std::size_t(zeros)]["sparse"]["indices"]["bufferView"] =
        d.view(std::vector<std::uint16_t>{1, 7});
    EXPECT_THROW(load_gltf_scene(d.write("gc_sparse_bad.gltf")), InputError);
}

TEST(GltfConformance, QuantizedPositionsAreReadAsIntegersUnlessNormalized) {
    Doc d;
    const std::vector<std::int16_t> q = {0, 0, 0, 4, 0, 0, 0, 4, 0};
    const int raw = d.accessor({{"bufferView", d.view(q)}, {"componentType", 5122}, {"count", 3},
                                {"type", "VEC3"}});
    const int norm = d.accessor({{"bufferView", d.view(q)}, {"componentType", 5122}, {"count", 3},
                                 {"type", "VEC3"}, {"normalized", true}});
    d.node({{"mesh", d.mesh(raw)}});
    d.node({{"mesh", d.mesh(norm)}});
    d.j["scenes"] = {{{"nodes", {0, 1}}}};
    d.j["extensionsUsed"] = {"KHR_mesh_quantization"};
    d.j["extensionsRequired"] = {"KHR_mesh_quantization"};
    Scene s = load_gltf_scene(d.write("gc_quant.gltf"));
    EXPECT_NEAR(mesh_area(s, 0), 8.0, 1e-6);
    const double n = 4.0 / 32767.0;
    EXPECT_NEAR(mesh_area(s, 1), 0.5 * n * n, 1e-12);
}

TEST(GltfConformance, MetallicSurfacesKeepOnlyTheirDiffusePart) {
    Doc d;
    d.j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.6, 0.4, 1}},
                                                   {"metallicFactor", 0.25}}}},
                        {{"name", "defaulted"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.6, 0.4, 1}}}}},
                        {{"name", "chrome"}, {"pbrMetallicRoughness", {{"metallicFactor", 1.0}}}},
                        {{"name", "lamp"}, {"emissiveFactor", {1.0, 1.0, 1.0}}}};  // (a metal that emits: seen)
    d.node({{"mesh", d.mesh(d.positions(kUnitTriangle), {{"material", 0}})}});
    d.j["scenes"] = {{{"nodes", {0}}}};
    std::vector<std::string> warnings;
    Scene s = load_gltf_scene(d.write("gc_metal.gltf"), &warnings);
    EXPECT_NEAR(s.materials[0].reflectance.x, 0.6f, 1e-6f);
    EXPECT_NEAR(s.materials[0].reflectance.z, 0.3f, 1e-6f);
    EXPECT_EQ(s.materials[1].reflectance, glm::vec3(0.0f));  // metallicFactor defaults to 1
    EXPECT_EQ(s.materials[2].reflectance, glm::vec3(0.0f));
    // the full metals are named, each once, the defaulted one as defaulted (Khronos' BoxTextured
    // gives no metallicFactor: a black box)
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_NE(warnings[0].find("'defaulted' is a metal"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("glTF's default"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[1].find("'chrome' is a metal"), std::string::npos) << warnings[1];
    EXPECT_EQ(warnings[1].find("glTF's default"), std::string::npos) << warnings[1];
}

TEST(GltfConformance, ASceneWithoutLightIsNamedBlack) {
    Doc d;
    d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}});
    d.j["scenes"] = {{{"nodes", {0}}}};
    Scene s = load_gltf_scene(d.write("gc_dark.gltf"));
    std::vector<std::string> warnings;
    prepare_patch_scene(s, default_frames(s, 24.0f), 0.5f, &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("black"), std::string::npos) << warnings[0];
}

TEST(GltfConformance, OrthographicCamerasKeepTheirMagnification) {
    Doc d;
    d.node({{"mesh", d.mesh(d.positions(kUnitTriangle))}});
    d.j["cameras"] = {{{"type", "orthographic"},
                       {"orthographic", {{"xmag", 3.0}, {"ymag", 2.0}, {"znear", 0.0}, {"zfar", 10.0}}}},
                      {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}};
    d.node({{"camera", 0}, {"translation", {0, 0, 5}}});
    d.j["scenes"] = {{{"nodes", {0, 1}}}};
    Scene s = load_gltf_scene(d.write("gc_ortho.gltf"));
    ASSERT_EQ(s.cameras.size(), 2u);
    EXPECT_TRUE(s.cameras[0].orthographic);
    EXPECT_EQ(s.cameras[0].xmag, 3.0f);
    EXPECT_EQ(s.cameras[0].ymag, 2.0f);
    EXPECT_FALSE(s.cameras[1].orthographic);
    d.j["cameras"][0]["orthographic"]["ymag"] = 0.0;
    EXPECT_THROW(load_gltf_scene(d.write("gc_ortho_bad.gltf")), InputError);
}

// KHR_draco_mesh_compression: a unit square encoded by libdraco's own encoder (positions
// quantized to 14 bits, texture coordinates to 12) decodes to the same square, uvs and all; the
// accessors of such a primitive carry only counts.
TEST(GltfConformance, DracoCompressedPrimitivesAreDecoded) {
    draco::TriangleSoupMeshBuilder builder;
    builder.Start(2);
    const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
    const int tex = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
    const float p[6][3] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    const float t[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
    for (int f = 0; f < 2; ++f) {
        builder.SetAttributeValuesForFace(pos, draco::FaceIndex(f), p[3 * f], p[3 * f + 1], p[3 * f + 2]);
        builder.SetAttributeValuesForFace(tex, draco::FaceIndex(f), t[3 * f], t[3 * f + 1], t[3 * f + 2]);
    }
    std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
    ASSERT_TRUE(mesh);
    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    enc.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
    draco::EncoderBuffer buf;
    ASSERT_TRUE(enc.EncodeMeshToBuffer(*mesh, &buf).ok());
    const std::vector<unsigned char> bytes(buf.data(), buf.data() + buf.size());

    Doc d;
    const int view = d.view(bytes);
    const int count = int(mesh->num_points());
    const int posacc = d.accessor({{"componentType", 5126}, {"count", count}, {"type", "VEC3"}});
    const int uvacc = d.accessor({{"componentType", 5126}, {"count", count}, {"type", "VEC2"}});
    const int idxacc = d.accessor({{"componentType", 5125}, {"count", 6}, {"type", "SCALAR"}});
    json prim = {{"attributes", {{"POSITION", posacc}, {"TEXCOORD_0", uvacc}}},
                 {"indices", idxacc},
                 {"extensions",
                  {{"KHR_draco_mesh_compression",
                    {{"bufferView", view},
                     {"attributes",
                      {{"POSITION", mesh->attribute(pos)->unique_id()},
                       {"TEXCOORD_0", mesh->attribute(tex)->unique_id()}}}}}}}};
    d.j["meshes"] = {{{"primitives", {prim}}}};
    d.node({{"mesh", 0}});
    d.j["scenes"] = {{{"nodes", {0}}}};
    d.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    d.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    Scene s = load_gltf_scene(d.write("gc_draco.gltf"));
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_NEAR(mesh_area(s, 0), 2.0, 1e-3);
    const auto& pr = s.meshes[0].primitives[0];
    EXPECT_EQ(pr.indices.size(), 6u);
    for (const auto& q : pr.positions) {
        EXPECT_NEAR(q.x, std::round(q.x), 1e-3f);
        EXPECT_NEAR(q.y, std::round(q.y), 1e-3f);
    }
    // the same file as a .glb (its indices accessor without a buffer view, as exporters write it)
    Scene g = load_gltf_scene(d.write_glb("gc_draco.glb"));
    EXPECT_NEAR(mesh_area(g, 0), 2.0, 1e-3);
    // a corrupt stream is refused by name
    d.bin[std::size_t(d.j["bufferViews"][std::size_t(view)]["byteOffset"].get<int>())] ^= 0xff;
    for (std::size_t k = 0; k < 8 && k < bytes.size(); ++k)
        d.bin[std::size_t(d.j["bufferViews"][std::size_t(view)]["byteOffset"].get<int>()) + k] = 0;
    EXPECT_THROW(load_gltf_scene(d.write("gc_draco_bad.gltf")), InputError);
}
