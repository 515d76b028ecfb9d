// patch_mesher.h — cuts every polygon of a triangle mesh into a regular grid of patches (a sliver
// triangle into bands), with OpenMesh recovering the quads an exporter split into triangle pairs.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace mflm {

// One patch: a planar triangle or convex quad, counter-clockwise seen from its front.
struct PatchPolygon {
    std::array<glm::vec3, 4> corners;
    std::array<glm::vec2, 4> uv{};  // texture coordinates of the corners (when given)
    int n_corners = 3;
    std::uint32_t source_polygon = 0;  // which merged input polygon it came from
};

// A polygon's regular grid of patches, what a hierarchy intersects in place of its patches
// (a hit's place in the polygon gives its patch: mf_grid_patch, kernels/shared/polygon_grid.h): the
// polygon's corners (the mesher's order: u runs c0 -> c1, v c0 -> c3 on a quad's bilinear map; a
// triangle's v runs a -> c), its cuts along u and v (a triangle: n both ways) and how many patches
// it makes (consecutive in the mesher's output). `mirrored`: placed by a transform that turned its
// winding, so its patches' corners run the other way. `banded`: a sliver cut into bands
// (triangle_grid.h), no grid: its patches' own triangles go in the hierarchy.
struct PolygonGrid {
    std::array<glm::vec3, 4> corners{};
    int n_corners = 3;
    int nu = 1, nv = 1;
    std::uint32_t count = 0;
    bool mirrored = false;
    bool banded = false;
};

// The most patches one scene is cut into (about 4 GB of patch data): more is an error that asks
// for a larger patch size, not an exhausted machine.
constexpr double kMaxPatches = 5e7;

struct MeshingStats {
    std::size_t input_triangles = 0;
    std::size_t polygons = 0;       // after merging triangle pairs into quads
    std::size_t quads = 0;
    std::size_t dropped_degenerate = 0;  // zero-area and needle triangles
    std::size_t contact_splits = 0;      // patches cut in four where a surface covers them in part
};

// Meshes one triangle list (positions in any space; three indices per triangle). Every polygon
// is cut so that no patch edge is longer than `patch_size`.
// `uvs` (one per position, or empty) are interpolated to the patch corners like the positions.
// `grids`, when given, is set to each polygon's grid (PatchPolygon::source_polygon indexes it).
std::vector<PatchPolygon> mesh_into_patches(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::uint32_t>& indices,
                                            float patch_size, MeshingStats* stats = nullptr,
                                            const std::vector<glm::vec2>& uvs = {},
                                            std::vector<PolygonGrid>* grids = nullptr);

// Area and unit normal (from the counter-clockwise winding) of a patch.
float patch_area(const PatchPolygon& p);
glm::vec3 patch_normal(const PatchPolygon& p);

}  // namespace mflm
