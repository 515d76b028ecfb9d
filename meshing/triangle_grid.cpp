// triangle_grid.cpp — regular triangle grids with barycentric corners (triangle_grid.h).
#include "meshing/triangle_grid.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace mflm {

TriangleExtents::TriangleExtents(const std::vector<std::uint32_t>& indices)
    : indices_(indices), longest_(indices.size() / 3, 0.0f), has_area_(indices.size() / 3, 0) {}

void TriangleExtents::add_pose(const std::vector<glm::vec3>& pose) {
    for (std::size_t t = 0; t + 2 < indices_.size(); t += 3) {
        const glm::vec3 a = pose[indices_[t]], b = pose[indices_[t + 1]], c = pose[indices_[t + 2]];
        const float l = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
        const float area = 0.5f * glm::length(glm::cross(b - a, c - a));
        if (!std::isfinite(l) || !std::isfinite(area)) continue;
        longest_[t / 3] = std::max(longest_[t / 3], l);
        // the mesher's rule for a triangle without area: under 1e-7 of its longest edge squared
        if (area > 1e-7f * l * l) has_area_[t / 3] = 1;
    }
}

std::vector<GridPatch> grid_triangles(const TriangleExtents& extents, float patch_size, MeshingStats* stats) {
    MFLM_CHECK(patch_size > 0.0f, "patch size " << patch_size);
    const std::vector<std::uint32_t>& indices = extents.indices();
    std::vector<GridPatch> out;
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const float longest = extents.longest(t / 3);
        if (stats) ++stats->input_triangles;
        if (!extents.has_area(t / 3)) {
            if (stats) ++stats->dropped_degenerate;
            continue;
        }
        const double cuts = std::ceil(double(longest) / double(patch_size));
        if (!(cuts * cuts + double(out.size()) <= kMaxPatches))
            throw InputError("patch size " + std::to_string(patch_size) + " cuts a deforming mesh into more than " +
                             std::to_string(kMaxPatches) + " patches; give a larger --patch-size");
        const int k = std::max(1, int(cuts));
        if (stats) ++stats->polygons;
        // grid point (i, j): i steps towards b, j towards c
        auto at = [&](int i, int j) {
            const float u = float(i) / float(k), v = float(j) / float(k);
            return glm::vec3(1.0f - u - v, u, v);
        };
        const auto tri = static_cast<std::uint32_t>(t / 3);
        for (int j = 0; j < k; ++j)
            for (int i = 0; i + j < k; ++i) {
                out.push_back({tri, {at(i, j), at(i + 1, j), at(i, j + 1)}});
                if (i + j + 1 < k) out.push_back({tri, {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}});
            }
    }
    return out;
}

PatchPolygon grid_polygon(const GridPatch& g, const std::vector<glm::vec3>& positions,
                          const std::vector<std::uint32_t>& indices, const std::vector<glm::vec2>& uvs) {
    PatchPolygon p;
    p.n_corners = 3;
    p.source_polygon = g.triangle;
    const std::size_t t = 3 * std::size_t(g.triangle);
    for (int c = 0; c < 3; ++c) {
        const glm::vec3& w = g.bary[std::size_t(c)];
        p.corners[std::size_t(c)] = w.x * positions[indices[t]] + w.y * positions[indices[t + 1]] +
                                    w.z * positions[indices[t + 2]];
        if (!uvs.empty())
            p.uv[std::size_t(c)] = w.x * uvs[indices[t]] + w.y * uvs[indices[t + 1]] + w.z * uvs[indices[t + 2]];
    }
    return p;
}

}  // namespace mflm
