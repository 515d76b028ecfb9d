// test_deformation.cpp — skinned and morphed meshes posed at a time: the Khronos samples
// SimpleMorph and SimpleSkin (data/khronos/) against their poses worked out by hand, and a posed
// mesh meshed in its pose, its patches' areas following it over the frames.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/patch_scene.h"
#include "scene/gltf_scene.h"
#include "util/error.h"

using namespace mflm;

namespace {

std::string khronos(const std::string& name) { return std::string(MFLM_DATA_DIR) + "/khronos/" + name; }

void expect_near(glm::vec3 got, glm::vec3 want, const std::string& what) {
    EXPECT_NEAR(got.x, want.x, 1e-5f) << what;
    EXPECT_NEAR(got.y, want.y, 1e-5f) << what;
    EXPECT_NEAR(got.z, want.z, 1e-5f) << what;
}

}  // namespace

// One triangle (0,0,0) (1,0,0) (0.5,0.5,0); target 0 moves the apex by (-1,1,0), target 1 by
// (1,1,0); default weights (0.5, 0.5); weights keyed (0,0) (0,1) (1,1) (1,0) (0,0) at t = 0..4.
TEST(Deformation, SimpleMorphFollowsItsWeights) {
    const Scene scene = load_gltf_scene(khronos("SimpleMorph.gltf"));
    ASSERT_EQ(scene.nodes.size(), 1u);
    EXPECT_TRUE(scene.posed(0));
    EXPECT_FLOAT_EQ(scene.duration(), 4.0f);
    const Primitive& prim = scene.meshes[0].primitives[0];
    ASSERT_EQ(prim.morph_targets.size(), 2u);
    expect_near(prim.positions[2], {0.5f, 1.5f, 0.0f}, "the file's default weights");
    const struct {
        float t;
        glm::vec3 apex;
    } poses[] = {{0.0f, {0.5f, 0.5f, 0}}, {0.5f, {1.0f, 1.0f, 0}}, {1.0f, {1.5f, 1.5f, 0}},
                 {2.0f, {0.5f, 2.5f, 0}}, {2.5f, {0.0f, 2.0f, 0}}, {3.0f, {-0.5f, 1.5f, 0}}, {9.0f, {0.5f, 0.5f, 0}}};
    for (const auto& p : poses) {
        const std::vector<glm::vec3> v = scene.posed_positions(0, 0, p.t);
        expect_near(v[0], {0, 0, 0}, "t " + std::to_string(p.t));
        expect_near(v[1], {1, 0, 0}, "t " + std::to_string(p.t));
        expect_near(v[2], p.apex, "apex at t " + std::to_string(p.t));
    }
}

// A strip of two columns of vertices at y = 0, 0.5 ... 2 skinned to joint 0 (at y = 1, fixed)
// and joint 1 (its child, rotated about z), weights (1,0) (.75,.25) (.5,.5) (.25,.75) (0,1) up
// the strip, both inverse bind matrices a translation by -1 in y; at t = 1 s joint 1 has turned
// 90 degrees: a vertex v moves to w0 v + w1 (pivot + R (v - pivot)), pivot (0, 1, 0).
TEST(Deformation, SimpleSkinBendsAboutItsJoint) {
    const Scene scene = load_gltf_scene(khronos("SimpleSkin.gltf"));
    ASSERT_EQ(scene.skins.size(), 1u);
    EXPECT_EQ(scene.nodes[0].skin, 0);
    EXPECT_TRUE(scene.posed(0));
    const Primitive& prim = scene.meshes[0].primitives[0];
    ASSERT_EQ(prim.influences, 4);
    const std::vector<glm::vec3> rest = scene.posed_positions(0, 0, 0.0f);
    for (std::size_t v = 0; v < rest.size(); ++v) expect_near(rest[v], prim.positions[v], "rest " + std::to_string(v));
    const std::vector<glm::vec3> bent = scene.posed_positions(0, 0, 1.0f);
    const float w1[] = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
    for (std::size_t v = 0; v < bent.size(); ++v) {
        const glm::vec3 p = prim.positions[v], pivot(0.0f, 1.0f, 0.0f);
        const glm::vec3 turned = pivot + glm::vec3(-(p.y - pivot.y), p.x - pivot.x, 0.0f);
        const float w = w1[v / 2];
        expect_near(bent[v], (1.0f - w) * p + w * turned, "vertex " + std::to_string(v) + " at t 1");
    }
}

TEST(Deformation, APosedMeshIsMeshedInItsPoseAndDeformsOverTheFrames) {
    const Scene scene = load_gltf_scene(khronos("SimpleMorph.gltf"));
    FrameRange frames;
    frames.fps = 1.0f;
    for (int first : {1, 2}) {
        frames.first = frames.last = first;
        std::vector<std::string> warnings;
        const PatchScene ps = prepare_patch_scene(scene, frames, 0.25f, &warnings);
        double area = 0.0;
        for (float a : ps.area) area += a;
        // the triangle's area is half its base (1) times the apex's height: 1.5 at t = 1, 2.5 at t = 2
        EXPECT_NEAR(area, first == 1 ? 0.75 : 1.25, 1e-4) << "frame " << first;
        for (const auto& w : warnings) EXPECT_EQ(w.find("changes shape"), std::string::npos) << w;
    }
    // over frames 0-4 it deforms: a group per frame, its patches' areas frame by frame
    frames.first = 0;
    frames.last = 4;
    const PatchScene ps = prepare_patch_scene(scene, frames, 0.25f);
    EXPECT_EQ(ps.groups.size(), 5u);
    ASSERT_EQ(ps.deformed.rows(), ps.patch_count());
    const double height[] = {0.5, 1.5, 2.5, 1.5, 0.5};  // the apex's at t = 0..4
    for (int f = 0; f < 5; ++f) {
        double area = 0.0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p) area += ps.area_at(p, f);
        EXPECT_NEAR(area, 0.5 * height[f], 1e-4) << "frame " << f;
    }
}

TEST(Deformation, TheLoaderRefusesABrokenSkin) {
    // the sample's skin with its second joint dropped: joint 1 of the mesh is past it
    std::ifstream in(khronos("SimpleSkin.gltf"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string joints = "\"joints\" : [ 1, 2 ]";
    const auto at = text.find(joints);
    ASSERT_NE(at, std::string::npos);
    const std::string broken = std::filesystem::temp_directory_path() / "mflm_broken_skin.gltf";
    std::ofstream(broken) << text.substr(0, at) + "\"joints\" : [ 1 ]" + text.substr(at + joints.size());
    try {
        load_gltf_scene(broken);
        ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("past its skin's 1 joints"), std::string::npos) << e.what();
    }
}
