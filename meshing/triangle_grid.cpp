// triangle_grid.cpp — regular triangle grids with barycentric corners (triangle_grid.h).
#include "meshing/triangle_grid.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace mflm {

TriangleExtents::TriangleExtents(const std::vector<std::uint32_t>& indices)
    : indices_(indices), edge_(indices.size() / 3 * 3, 0.0f), has_area_(indices.size() / 3, 0) {}

void TriangleExtents::add_pose(const std::vector<glm::vec3>& pose) {
    for (std::size_t t = 0; t + 2 < indices_.size(); t += 3) {
        const glm::vec3 a = pose[indices_[t]], b = pose[indices_[t + 1]], c = pose[indices_[t + 2]];
        const float e[3] = {glm::length(b - a), glm::length(c - b), glm::length(a - c)};
        const float l = std::max({e[0], e[1], e[2]});
        const float area = 0.5f * glm::length(glm::cross(b - a, c - a));
        if (!std::isfinite(l) || !std::isfinite(area)) continue;
        for (int k = 0; k < 3; ++k) edge_[t + std::size_t(k)] = std::max(edge_[t + std::size_t(k)], e[k]);
        // the mesher's rule for a triangle without area: under 1e-7 of its longest edge squared
        if (area > 1e-7f * l * l) has_area_[t / 3] = 1;
    }
}

std::vector<std::array<glm::vec3, 3>> band_corners(int apex, int k, int n) {
    glm::vec3 a(0.0f), b(0.0f), c(0.0f);
    a[apex] = 1.0f;
    b[(apex + 1) % 3] = 1.0f;
    c[(apex + 2) % 3] = 1.0f;
    // the points at j / k along the apex's two edges bound band j, the points at i / n between
    // them its pieces
    auto along = [&](const glm::vec3& end, int j) { return j == k ? end : a + (float(j) / float(k)) * (end - a); };
    auto at = [&](int j, int i) {
        const glm::vec3 pb = along(b, j), pc = along(c, j);
        return i == 0 ? pb : i == n ? pc : pb + (float(i) / float(n)) * (pc - pb);
    };
    std::vector<std::array<glm::vec3, 3>> out;
    out.reserve(std::size_t(n) * std::size_t(2 * k - 1));
    for (int i = 0; i < n; ++i) out.push_back({a, at(1, i), at(1, i + 1)});
    for (int j = 1; j < k; ++j)
        for (int i = 0; i < n; ++i) {
            out.push_back({at(j, i), at(j + 1, i), at(j + 1, i + 1)});
            out.push_back({at(j, i), at(j + 1, i + 1), at(j, i + 1)});
        }
    return out;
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
        const float edge[3] = {extents.edge(t / 3, 0), extents.edge(t / 3, 1), extents.edge(t / 3, 2)};
        const int apex = band_apex(edge);
        const double cuts = std::max(1.0, std::ceil(double(longest) / double(patch_size)));
        const double across = std::max(1.0, std::ceil(double(edge[(apex + 1) % 3]) / double(patch_size)));
        // (a sliver's bands counted as bands; the cuts checked before they are made ints)
        const bool bands = cuts <= kMaxPatches && banded_cut(int(cuts), int(across));
        if (!((bands ? across * (2.0 * cuts - 1.0) : cuts * cuts) + double(out.size()) <= kMaxPatches))
            throw InputError("patch size " + std::to_string(patch_size) + " cuts a deforming mesh into more than " +
                             std::to_string(kMaxPatches) + " patches; give a larger --patch-size");
        const int k = int(cuts), n = int(across);
        if (stats) ++stats->polygons;
        const auto tri = static_cast<std::uint32_t>(t / 3);
        if (bands) {
            for (const auto& corners : band_corners(apex, k, n)) out.push_back({tri, corners, true});
            continue;
        }
        // grid point (i, j): i steps towards b, j towards c
        auto at = [&](int i, int j) {
            const float u = float(i) / float(k), v = float(j) / float(k);
            return glm::vec3(1.0f - u - v, u, v);
        };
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
