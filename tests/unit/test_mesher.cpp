// test_mesher.cpp — regular patch grids: quads recovered from triangle pairs, sizes bounded,
// area conserved, winding kept.
#include <gtest/gtest.h>

#include "meshing/patch_mesher.h"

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
