// test_gltf.cpp — the glTF loader: materials, emission strength, animation, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "io/image_io.h"
#include "scene/gltf_scene.h"
#include "support/test_util.h"
#include "util/error.h"

using namespace mflm;
using namespace mflm::testing;

TEST(Gltf, LoadsMaterialsEmissionAndAnimation) {
    GScene g = sliding_plate(24);
    g.materials[0].strength = 3.0f;
    g.materials[0].emissive = glm::vec3(0.5f, 0.25f, 1.0f);
    Scene s = load_gltf_scene(write_temp(g, "g_load.gltf"));
    ASSERT_EQ(s.nodes.size(), 3u);
    EXPECT_EQ(s.nodes[0].name, "emitter");
    const Material& m = s.material(s.meshes[0].primitives[0].material);
    EXPECT_NEAR(m.emission.x, 3.14159265f * 1.5f, 1e-5f);  // E = pi * L_e * strength
    EXPECT_NEAR(m.emission.y, 3.14159265f * 0.75f, 1e-5f);
    EXPECT_TRUE(s.material(s.meshes[2].primitives[0].material).double_sided);
    EXPECT_NEAR(s.duration(), 23.0f / 24.0f, 1e-6f);
    FrameRange fr = default_frames(s, 24.0f);
    EXPECT_EQ(fr.first, 0);
    EXPECT_EQ(fr.last, 23);
    PatchScene ps = prepare_patch_scene(s, fr, 0.5f);
    ASSERT_EQ(ps.groups.size(), 1u);  // only the plate moves
    EXPECT_EQ(ps.groups[0].node, 2);
}

TEST(Gltf, BadInputIsAnInputErrorNamingTheFile) {
    std::string missing = temp_path("nope.gltf");
    EXPECT_THROW(load_gltf_scene(missing), InputError);
    auto write = [](const std::string& name, const std::string& text) {
        std::string p = temp_path(name);
        std::ofstream(p) << text;
        return p;
    };
    const std::string cases[] = {
        "{ not json",
        R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":5}}]}],
            "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})",
        R"({"asset":{"version":"2.0"},"nodes":[{"mesh":3}],"scenes":[{"nodes":[0]}]})",
        R"({"asset":{"version":"2.0"},"materials":[{"pbrMetallicRoughness":{"baseColorFactor":[2,0,0,1]}}]})",
        R"({"asset":{"version":"2.0"},"materials":[{"emissiveFactor":[-1,0,0]}]})",
    };
    int k = 0;
    for (const auto& text : cases) {
        std::string p = write("g_bad" + std::to_string(k++) + ".gltf", text);
        try {
            load_gltf_scene(p);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(load_gltf_scene(write("g_bad.obj", "v 0 0 0")), InputError);
}

TEST(Gltf, IndicesPastTheVertexCountAreRejected) {
    GScene g = parallel_squares(1.0f, 0.5f, 1.0f);
    g.meshes[0].indices[2] = 40;
    try {
        load_gltf_scene(write_temp(g, "g_idx.gltf"));
        FAIL() << "accepted an index past the vertex count";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("past the vertex count"), std::string::npos);
    }
}

// baseColorTexture: decoded from sRGB, averaged over each patch, multiplying the factor.
TEST(Gltf, BaseColorTextureIsAveragedOverEachPatch) {
    // a 2 x 1 texture, black then white (sRGB 0 and 255 are linear 0 and 1), clamped: over the
    // whole quad u in [0, 1] the bilinear texture averages exactly 0.5
    const std::string png = temp_path("g_tex.png");
    write_png(png, 2, 1, {0, 0, 0, 255, 255, 255});
    GScene g;
    g.materials.push_back({"textured", glm::vec3(0.8f), glm::vec3(0.0f), 1.0f, false, "g_tex.png"});
    GMesh m;
    m.name = "floor";
    m.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    g.meshes.push_back(m);
    Scene s = load_gltf_scene(write_temp(g, "g_tex.gltf"));
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2);
    PatchScene ps = prepare_patch_scene(s, default_frames(s, 24.0f), 0.25f);
    ASSERT_EQ(ps.patch_count(), 16u);
    double mean = 0;
    float left = 1, right = 0;
    for (std::size_t p = 0; p < 16; ++p) {
        mean += ps.reflectance[p].x * ps.area[p];
        const float cx = (ps.polygon[p].corners[0].x + ps.polygon[p].corners[2].x) / 2;
        if (cx < 0.2f) left = std::min(left, ps.reflectance[p].x);
        if (cx > 0.8f) right = std::max(right, ps.reflectance[p].x);
    }
    EXPECT_NEAR(mean, 0.8 * 0.5, 0.01);  // the area is 1
    EXPECT_LT(left, 0.05f);               // the black side
    EXPECT_GT(right, 0.75f);              // the white side: 0.8 x 1
}

// KHR_texture_transform on the base colour: the spec's own example (offset [0, 1], rotation a
// quarter turn, scale 0.5: the lower-left quarter of the image, turned) maps the quad's uv corners
// onto that quarter, and a transform that flips u turns the black-to-white texture around.
TEST(Gltf, TextureTransformMovesTheUvs) {
    const std::string png = temp_path("g_tt.png");
    write_png(png, 2, 1, {0, 0, 0, 255, 255, 255});
    GScene g;
    g.materials.push_back({"textured", glm::vec3(0.8f), glm::vec3(0.0f), 1.0f, false, "g_tt.png"});
    GMesh m;
    m.name = "floor";
    m.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    g.meshes.push_back(m);
    const std::string path = write_temp(g, "g_tt.gltf");
    nlohmann::json j = nlohmann::json::parse(std::ifstream(path));
    auto& info = j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"];
    info["extensions"]["KHR_texture_transform"] = {
        {"offset", {0, 1}}, {"rotation", 1.57079632679}, {"scale", {0.5, 0.5}}};
    j["extensionsUsed"].push_back("KHR_texture_transform");
    std::ofstream(path) << j.dump();
    Scene s = load_gltf_scene(path);
    const auto& uv = s.meshes[0].primitives[0].texcoords;
    ASSERT_EQ(uv.size(), 4u);
    const glm::vec2 want[4] = {{0, 1}, {0, 0.5f}, {0.5f, 0.5f}, {0.5f, 1}};
    for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(uv[std::size_t(k)].x, want[k].x, 1e-6f) << k;
        EXPECT_NEAR(uv[std::size_t(k)].y, want[k].y, 1e-6f) << k;
    }
    // u' = 1 - u: the white side is now at x = 0
    info["extensions"]["KHR_texture_transform"] = {{"offset", {1, 0}}, {"scale", {-1, 1}}};
    std::ofstream(path) << j.dump();
    Scene f = load_gltf_scene(path);
    PatchScene ps = prepare_patch_scene(f, default_frames(f, 24.0f), 0.25f);
    float left = 0, right = 1;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        const float cx = (ps.polygon[p].corners[0].x + ps.polygon[p].corners[2].x) / 2;
        if (cx < 0.2f) left = std::max(left, ps.reflectance[p].x);
        if (cx > 0.8f) right = std::min(right, ps.reflectance[p].x);
    }
    EXPECT_GT(left, 0.75f);
    EXPECT_LT(right, 0.05f);
}
