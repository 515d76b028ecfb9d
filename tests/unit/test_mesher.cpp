// test_mesher.cpp — regular patch grids: quads recovered from triangle pairs, sizes bounded,
// area conserved, winding kept; a deforming mesh's triangle grids and a sliver's bands.
#include <gtest/gtest.h>

#include "meshing/patch_mesher.h"
#include "meshing/triangle_grid.h"

using namespace mflm;

TEST(Mesher, QuadFromTwoTrianglesIsARegularGrid) {
    std::vector<glm::vec3> pos = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
    MeshingStats st;
    auto patches = mesh_into_patches(pos, idx, 0.5f, &st);
    EXPECT_EQ(st.quads, 1u);
    ASSERT_EQ(patches.size(), 8u);  // 4 x 2 cells
    double area = 0;
    for (const auto& p : patches) {
        EXPECT_EQ(p.n_corners, 4);
        EXPECT_NEAR(patch_area(p), 0.25f, 1e-6f);
        EXPECT_NEAR(patch_normal(p).z, 1.0f, 1e-6f);
        area += patch_area(p);
    }
    EXPECT_NEAR(area, 2.0, 1e-5);
}

TEST(Mesher, TriangleGridAndNoLongEdges) {
    std::vector<glm::vec3> pos = {{0, 0, 0}, {0, 0, 3}, {0, 3, 0}};  // normal -x... ccw: (b-a)x(c-a)
    std::vector<std::uint32_t> idx = {0, 1, 2};
    auto patches = mesh_into_patches(pos, idx, 1.1f);
    // the longest edge is 3 sqrt 2 = 4.24 -> 4 cuts -> 16 triangles
    ASSERT_EQ(patches.size(), 16u);
    double area = 0;
    for (const auto& p : patches) {
        for (int k = 0; k < 3; ++k)
            EXPECT_LE(glm::length(p.corners[std::size_t(k)] - p.corners[std::size_t((k + 1) % 3)]), 1.1f);
        EXPECT_NEAR(patch_normal(p).x, -1.0f, 1e-6f);
        area += patch_area(p);
    }
    EXPECT_NEAR(area, 4.5, 1e-5);
}

TEST(Mesher, NonCoplanarPairsStayTriangles) {
    std::vector<glm::vec3> pos = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.3f}, {0, 1, 0}};
    std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
    MeshingStats st;
    auto patches = mesh_into_patches(pos, idx, 10.0f, &st);
    EXPECT_EQ(st.quads, 0u);
    EXPECT_EQ(patches.size(), 2u);
}

TEST(Mesher, DegenerateTrianglesAreDropped) {
    std::vector<glm::vec3> pos = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
    std::vector<std::uint32_t> idx = {0, 1, 2, 0, 1, 3, 1, 1, 3};
    MeshingStats st;
    auto patches = mesh_into_patches(pos, idx, 10.0f, &st);
    EXPECT_EQ(st.dropped_degenerate, 2u);
    EXPECT_EQ(patches.size(), 1u);
}

// A deforming mesh's sliver (a 4.6 long needle, 0.2 wide at its base, as Khronos' RiggedSimple
// has) at patch size 0.15 is cut into 31 bands of 2 pieces, 122 patches for the 961 of a 31 x 31
// grid; in every pose the bands tile it (area conserved), keep its winding and stay within
// twice the patch size. A well-shaped triangle stays a grid.
TEST(Mesher, ADeformingSliverIsCutIntoBandsThatTileIt) {
    const std::vector<std::uint32_t> idx = {0, 1, 2, 3, 4, 5};
    const std::vector<glm::vec3> rest = {{0, 0, 0}, {4.6f, 0.1f, 0}, {4.6f, -0.1f, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
    std::vector<glm::vec3> bent = rest;
    bent[1] = {4.0f, 1.5f, 0.3f};  // a later frame's pose, the needle's tip moved
    bent[2] = {4.1f, 1.4f, 0.2f};
    TriangleExtents extents(idx);
    extents.add_pose(rest);
    extents.add_pose(bent);
    const std::vector<GridPatch> grid = grid_triangles(extents, 0.15f);
    std::size_t needle = 0, other = 0;
    for (const GridPatch& g : grid) {
        if (g.triangle == 0) {
            ++needle;
            EXPECT_TRUE(g.banded);
        } else {
            ++other;
            EXPECT_FALSE(g.banded);
        }
    }
    EXPECT_EQ(needle, 122u);
    EXPECT_EQ(other, 100u);  // longest edge sqrt 2: 10 cuts, 10 x 10
    const std::vector<const std::vector<glm::vec3>*> poses = {&rest, &bent};
    for (const std::vector<glm::vec3>* pose : poses) {
        const glm::vec3 a = (*pose)[0], b = (*pose)[1], c = (*pose)[2];
        const glm::vec3 n = glm::cross(b - a, c - a);
        double area = 0.0;
        for (const GridPatch& g : grid) {
            if (g.triangle != 0) continue;
            const PatchPolygon p = grid_polygon(g, *pose, idx);
            area += patch_area(p);
            const glm::vec3 m = glm::cross(p.corners[1] - p.corners[0], p.corners[2] - p.corners[0]);
            EXPECT_GT(glm::dot(m, n), 0.0f);  // the needle's winding
            if (pose == &rest) {
                for (int e = 0; e < 3; ++e)
                    EXPECT_LE(glm::length(p.corners[std::size_t((e + 1) % 3)] - p.corners[std::size_t(e)]), 0.3f);
            }
        }
        EXPECT_NEAR(area, 0.5 * double(glm::length(n)), 1e-5 * double(glm::length(n)));
    }
}

// The same needle in a still mesh (a triangle no partner makes a quad with): 122 band patches,
// its grid marked banded (so the hierarchy holds its patches' own triangles), area and winding
// kept.
TEST(Mesher, AStillSliverIsCutIntoBands) {
    const std::vector<glm::vec3> pos = {{0, 0, 0}, {4.6f, 0.1f, 0}, {4.6f, -0.1f, 0}};
    const std::vector<std::uint32_t> idx = {0, 2, 1};  // (facing +z)
    std::vector<PolygonGrid> grids;
    const auto patches = mesh_into_patches(pos, idx, 0.15f, nullptr, {}, &grids);
    ASSERT_EQ(grids.size(), 1u);
    EXPECT_TRUE(grids[0].banded);
    EXPECT_EQ(patches.size(), 122u);
    double area = 0.0;
    for (const auto& p : patches) {
        EXPECT_GT(patch_normal(p).z, 0.99f);
        area += patch_area(p);
    }
    EXPECT_NEAR(area, 0.46, 1e-5);
}
