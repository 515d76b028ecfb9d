// triangle_grid.h — a deforming mesh cut into patches that move with it: every triangle into a
// regular grid of k x k sub-triangles, each patch corner kept as barycentric coordinates of its
// source triangle, so the patch follows the triangle's vertices from frame to frame.
#pragma once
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
};

// Each triangle of `indices`' longest edge over the poses (the vertices at each frame) and
// whether it has area in any of them, the poses given one at a time: a long animation's poses
// are never held together. (`indices` must outlive it.)
class TriangleExtents {
public:
    explicit TriangleExtents(const std::vector<std::uint32_t>& indices);
    TriangleExtents(std::vector<std::uint32_t>&&) = delete;  // (it keeps a reference)
    void add_pose(const std::vector<glm::vec3>& pose);
    const std::vector<std::uint32_t>& indices() const { return indices_; }
    float longest(std::size_t triangle) const { return longest_[triangle]; }
    bool has_area(std::size_t triangle) const { return has_area_[triangle] != 0; }

private:
    const std::vector<std::uint32_t>& indices_;
    std::vector<float> longest_;
    std::vector<std::uint8_t> has_area_;
};

// Cuts every triangle into k^2 sub-triangles, k the least for which no edge is longer than
// patch_size in any pose the extents saw; triangles without area in every pose are dropped and
// counted in `stats` (one that has area at some frame is kept: a part that grows from nothing).
std::vector<GridPatch> grid_triangles(const TriangleExtents& extents, float patch_size,
                                      MeshingStats* stats = nullptr);

// The patch's polygon over the triangle list's vertices `positions` (a frame's pose), uvs
// interpolated when given.
PatchPolygon grid_polygon(const GridPatch& g, const std::vector<glm::vec3>& positions,
                          const std::vector<std::uint32_t>& indices, const std::vector<glm::vec2>& uvs = {});

}  // namespace mflm
