// triangle_grid.h — a deforming mesh cut into patches that move with it: every triangle into a
// regular grid of k x k sub-triangles (a sliver: into bands across its length), each patch
// corner kept as barycentric coordinates of its source triangle, so the patch follows the
// triangle's vertices from frame to frame.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "meshing/patch_mesher.h"

namespace mflm {

// One patch of a deforming mesh: its source triangle (index into the triangle list) and the
// barycentric coordinates of its three corners there (weights of the triangle's vertices).
struct GridPatch {
    std::uint32_t triangle = 0;
    std::array<glm::vec3, 3> bary{};
    bool banded = false;  // its triangle is cut into bands, not a k x k grid
};

// Each triangle of `indices`' edges at their longest over the poses (the vertices at each
// frame) and whether it has area in any of them, the poses given one at a time: a long
// animation's poses are never held together. (`indices` must outlive it.)
class TriangleExtents {
public:
    explicit TriangleExtents(const std::vector<std::uint32_t>& indices);
    TriangleExtents(std::vector<std::uint32_t>&&) = delete;  // (it keeps a reference)
    void add_pose(const std::vector<glm::vec3>& pose);
    const std::vector<std::uint32_t>& indices() const { return indices_; }
    float longest(std::size_t triangle) const {
        return std::max({edge_[3 * triangle], edge_[3 * triangle + 1], edge_[3 * triangle + 2]});
    }
    // edge e (from the triangle's vertex e to the next) at its longest
    float edge(std::size_t triangle, int e) const { return edge_[3 * triangle + std::size_t(e)]; }
    bool has_area(std::size_t triangle) const { return has_area_[triangle] != 0; }

private:
    const std::vector<std::uint32_t>& indices_;
    std::vector<float> edge_;  // 3 per triangle
    std::vector<std::uint8_t> has_area_;
};

// Cuts every triangle into k^2 sub-triangles, k the least for which no edge is longer than
// patch_size in any pose the extents saw; triangles without area in every pose are dropped and
// counted in `stats` (one that has area at some frame is kept: a part that grows from nothing).
// A sliver is cut instead into k bands across its length from the apex opposite its shortest
// edge, each band into n pieces across (n cuts of that edge at its longest, the apex's band a
// fan of n triangles, the others' pieces trapezoids of two): n (2k - 1) patches (banded), taken
// when at most half of k^2 and k is kBandsFrom or more (a 4.6 m needle of a skinned cylinder at
// 0.15, 0.2 wide: 122 for 961). Their edges are at most patch_size along and across, their
// diagonals at most twice it. A banded triangle's patches go in the hierarchy as their own
// triangles (a grid's patches are found from the file triangle's one), so only a sliver cut
// into many patches is banded.
constexpr int kBandsFrom = 16;
// Whether a triangle cut k times along its longest edge and n times across its shortest is a
// sliver to band (rather than a k x k grid).
inline bool banded_cut(int k, int n) { return k >= kBandsFrom && 2.0 * double(n) * double(2 * k - 1) <= double(k) * double(k); }
// The corner opposite a triangle's shortest edge (edge e runs from corner e to the next).
inline int band_apex(const float edge[3]) {
    int base = 0;
    for (int e = 1; e < 3; ++e)
        if (edge[e] < edge[base]) base = e;
    return (base + 2) % 3;
}
// A sliver's bands from corner `apex` (the others follow it in the triangle's order, so every
// patch keeps its winding): k bands, n pieces across each, as barycentric corners, in order.
std::vector<std::array<glm::vec3, 3>> band_corners(int apex, int k, int n);
std::vector<GridPatch> grid_triangles(const TriangleExtents& extents, float patch_size,
                                      MeshingStats* stats = nullptr);

// The patch's polygon over the triangle list's vertices `positions` (a frame's pose), uvs
// interpolated when given.
PatchPolygon grid_polygon(const GridPatch& g, const std::vector<glm::vec3>& positions,
                          const std::vector<std::uint32_t>& indices, const std::vector<glm::vec2>& uvs = {});

}  // namespace mflm
