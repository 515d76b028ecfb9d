// test_gltf.cpp — the glTF loader: materials, emission strength, animation, and bad input.
#include <gtest/gtest.h>

#include <fstream>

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
