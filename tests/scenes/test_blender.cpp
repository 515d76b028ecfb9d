// test_blender.cpp — files written by Blender 3.4's own glTF exporter (data/blender_room.*,
// made by data/blender/make_scene.py): double-sided materials, KHR_materials_emissive_strength,
// animation starting after t = 0, .glb and .gltf of the same scene.
#include <gtest/gtest.h>

#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {
std::string data(const std::string& name) { return std::string(MFLM_DATA_DIR) + "/" + name; }
}  // namespace

TEST(Blender, ExportedSceneLoadsAsMade) {
    for (const char* file : {"blender_room.glb", "blender_room.gltf"}) {
        Scene s = load_gltf_scene(data(file));
        FrameRange fr = default_frames(s, 24.0f);
        EXPECT_EQ(fr.first, 0) << file;
        EXPECT_EQ(fr.last, 40) << file;  // keys at Blender frames 10 and 40
        PatchScene ps = prepare_patch_scene(s, fr, 0.25f);
        ASSERT_EQ(ps.groups.size(), 1u) << file;
        EXPECT_EQ(s.nodes[std::size_t(ps.groups[0].node)].name, "cube");
        std::uint32_t card = 0, lamp = 0;
        for (const auto& m : ps.meshes) {
            if (m.name == "card") card = m.count;
            if (m.name == "lamp") lamp = m.first;
        }
        // the card is double-sided: an even number of patches, the back ones mirror the front
        ASSERT_GT(card, 0u);
        EXPECT_EQ(card % 2, 0u);
        // emission: pi * emissiveFactor * emissiveStrength (5)
        EXPECT_NEAR(ps.emission[lamp].x, 3.14159265f * 5.0f, 1e-4f);
        EXPECT_NEAR(ps.emission[lamp].y, 3.14159265f * 4.5f, 1e-4f);
    }
}

TEST(Blender, GlbAndGltfSolveToTheSameNumbers) {
    SolveOptions o;
    o.lines = 40000;
    std::vector<float> result[2];
    int k = 0;
    for (const char* file : {"blender_room.glb", "blender_room.gltf"}) {
        Scene s = load_gltf_scene(data(file));
        FrameRange fr = default_frames(s, 24.0f);
        fr.last = 12;
        PatchScene ps = prepare_patch_scene(s, fr, 0.25f);
        Solution sol = solve(test_cl(), ps, o);
        result[k++] = sol.radiosity;
        EXPECT_GT(mesh_radiosity(ps, sol, "room", 0), 0.0);
    }
    EXPECT_EQ(result[0], result[1]);
}
