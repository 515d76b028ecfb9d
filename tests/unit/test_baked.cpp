// test_baked.cpp — the baked meshes export and view write: vertices shared where a smooth surface's
// corners meet, kept apart across creases and material edges, coloured as the renderer averages.
#include <gtest/gtest.h>

#include <cstring>

#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "io/baked_gltf.h"
#include "render/baked_scene.h"

namespace mflm {
namespace {

AnimationPatch unit_quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 reflectance) {
    AnimationPatch p;
    p.n_corners = 4;
    p.corners[0] = a;
    p.corners[1] = b;
    p.corners[2] = c;
    p.corners[3] = d;
    p.normal = glm::normalize(glm::cross(b - a, c - a));
    p.area = glm::length(glm::cross(b - a, d - a));
    p.reflectance = reflectance;
    return p;
}

// Two unit quads sharing the edge x = 1, the second flat, folded down by `fold` or of another
// reflectance; B = 1 and 3.
RadiosityAnimation two_quads(bool fold, bool other_material) {
    RadiosityAnimation r;
    r.patches.push_back(unit_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, glm::vec3(0.5f)));
    const glm::vec3 far0 = fold ? glm::vec3(1, 0, -1) : glm::vec3(2, 0, 0);
    const glm::vec3 far1 = fold ? glm::vec3(1, 1, -1) : glm::vec3(2, 1, 0);
    r.patches.push_back(unit_quad({1, 0, 0}, far0, far1, {1, 1, 0}, glm::vec3(other_material ? 0.3f : 0.5f)));
    r.meshes.push_back({"pair", 0, 0, 2, -1});
    r.radiosity = {1, 1, 1, 3, 3, 3};
    index_patch_vertices(r);
    return r;
}

TEST(BakedScene, ASmoothSurfaceSharesItsCornersAndACreaseOrMaterialEdgeKeepsThemApart) {
    EXPECT_EQ(BakedScene(two_quads(false, false)).vertex_count(), 6u);
    EXPECT_EQ(BakedScene(two_quads(true, false)).vertex_count(), 8u);
    EXPECT_EQ(BakedScene(two_quads(false, true)).vertex_count(), 8u);
    const BakedScene s(two_quads(false, false));
    EXPECT_EQ(s.triangle_count(), 4u);
}

TEST(BakedScene, AVertexHoldsTheAreaWeightedMeanOfItsSurfacesPatches) {
    const RadiosityAnimation r = two_quads(false, false);
    const BakedScene s(r);
    std::vector<glm::vec3> radiance, pos;
    s.radiance(0, radiance);
    s.positions(0, 0, pos);
    ASSERT_EQ(radiance.size(), 6u);
    for (std::size_t v = 0; v < 6; ++v) {
        const float expect = pos[v].x == 0.0f ? 1.0f : pos[v].x == 1.0f ? 2.0f : 3.0f;  // B / pi
        EXPECT_NEAR(radiance[v].x * 3.14159265f, expect, 1e-5f) << "vertex at x = " << pos[v].x;
    }
}

// Group 0's 3x4 rows at two frames: a translation, then `second`.
void two_frames(RadiosityAnimation& r, const std::vector<float>& second) {
    r.first_frame = 0;
    r.last_frame = 1;
    r.group_nodes = {0};
    r.group_forward = {{1, 0, 0, 1, 0, 1, 0, 2, 0, 0, 1, 3}};
    r.group_forward[0].insert(r.group_forward[0].end(), second.begin(), second.end());
    r.radiosity.resize(2 * r.patches.size() * 3, 1.0f);
    for (AnimationPatch& p : r.patches) p.group = 0;
    r.meshes[0].group = 0;
}

// node matrix x node-space position == the patch corner the renderer places, at every frame
void expect_placed_as_rendered(const RadiosityAnimation& r, const BakedScene& s) {
    std::vector<glm::vec3> pos;
    for (int f = 0; f < r.frame_count(); ++f) {
        s.positions(0, f, pos);
        const std::array<float, 16> m = s.node_matrix(0, f);
        for (std::size_t v = 0; v < pos.size(); ++v) {
            const glm::vec4 q = glm::make_mat4(m.data()) * glm::vec4(pos[v], 1.0f);
            const std::uint32_t corner = s.meshes()[0].corner[v];
            const glm::vec3 w = r.world_corner(corner / 4, f, corner % 4);
            EXPECT_NEAR(glm::length(glm::vec3(q) - w), 0.0f, 1e-5f) << "frame " << f << " vertex " << v;
        }
    }
}

TEST(BakedScene, AMovingMeshIsItsGroupsSpaceUnderItsMatrixAndAShearedOneIsPlacedInTheWorld) {
    RadiosityAnimation r = two_quads(true, false);
    two_frames(r, {0, -2, 0, 5, 2, 0, 0, 0, 0, 0, 2, -1});  // a quarter turn about z, scaled 2
    const BakedScene turned(r);
    EXPECT_FALSE(turned.meshes()[0].world_positions);
    expect_placed_as_rendered(r, turned);
    RadiosityAnimation sheared = two_quads(true, false);
    two_frames(sheared, {1, 0.5f, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0});
    const BakedScene s(sheared);
    EXPECT_TRUE(s.meshes()[0].world_positions);
    EXPECT_EQ(s.node_matrix(0, 1)[12], 0.0f);
    expect_placed_as_rendered(sheared, s);
}

TEST(BakedScene, CornersADeformationPartsStayApartAndTheOthersShareAVertex) {
    RadiosityAnimation r;
    auto tri = [](glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        AnimationPatch p;
        p.corners[0] = a;
        p.corners[1] = b;
        p.corners[2] = c;
        p.normal = glm::vec3(0, 0, 1);
        p.area = 0.5f;
        p.reflectance = glm::vec3(0.5f);
        return p;
    };
    r.patches = {tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), tri({1, 0, 0}, {1, 1, 0}, {0, 1, 0})};
    r.meshes.push_back({"skin", 0, 0, 2, -1});
    r.first_frame = 0;
    r.last_frame = 1;
    r.radiosity.assign(2 * 2 * 3, 1.0f);
    r.deformed_row = {0, 1};
    const std::vector<glm::vec3> rest = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    std::vector<glm::vec3> later = rest;
    later[5] = {0, 1, 0.001f};  // the second triangle's corner at (0, 1) parts from the first's
    r.deformed_corners = rest;
    r.deformed_corners.insert(r.deformed_corners.end(), later.begin(), later.end());
    index_patch_vertices(r);
    const BakedScene s(r);
    EXPECT_TRUE(s.meshes()[0].deforming);
    EXPECT_EQ(s.vertex_count(), 5u) << "(1, 0) shared, (0, 1) parted";
    expect_placed_as_rendered(r, s);
}

TEST(BakedGltf, AFrameHoldsEveryVertexItsColourAndItsTriangles) {
    const RadiosityAnimation r = two_quads(true, false);
    const BakedScene s(r);
    const std::vector<glm::vec3> colour(s.vertex_count(), glm::vec3(0.25f));
    const std::vector<unsigned char> glb = baked_frame_glb(r, s, 0, colour);
    ASSERT_GE(glb.size(), 20u);
    std::uint32_t head[5];
    std::memcpy(head, glb.data(), 20);
    EXPECT_EQ(head[0], 0x46546C67u);
    EXPECT_EQ(head[2], glb.size());
    const nlohmann::json doc = nlohmann::json::parse(std::string(glb.begin() + 20, glb.begin() + 20 + head[3]));
    const nlohmann::json& prim = doc["meshes"][0]["primitives"][0];
    EXPECT_EQ(doc["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], 8);
    EXPECT_EQ(doc["accessors"][prim["attributes"]["COLOR_0"].get<int>()]["count"], 8);
    EXPECT_EQ(doc["accessors"][prim["indices"].get<int>()]["count"], 12);
    EXPECT_FALSE(prim["attributes"].contains("_RADIANCE"));
    EXPECT_EQ(doc["extensionsUsed"][0], "KHR_materials_unlit");
    EXPECT_EQ(doc["accessors"][prim["attributes"]["POSITION"].get<int>()]["min"][2], -1.0);
}

}  // namespace
}  // namespace mflm
