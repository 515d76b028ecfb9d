// polygon_triangles.cpp — polygons, not patches, in the hierarchies (polygon_triangles.h).
#include "engine/polygon_triangles.h"

#include "util/error.h"

#include <cmath>
#include <cstring>
#include <utility>

namespace mflm {
namespace {

MfTriangle triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, std::uint32_t word) {
    MfTriangle t{};
    for (int j = 0; j < 3; ++j) {
        t.v0[j] = a[j];
        t.v1[j] = b[j];
        t.v2[j] = c[j];
    }
    t.patch = word;
    return t;
}

mf_u32 float_bits(float f) {
    mf_u32 u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

// Where a quad's c2 lies in the frame (c1 - c0, c3 - c0), as MfTriangle::shape: by least squares
// in double (the quad is planar; float would lose 1/sin^2 of the corner's angle). False when the
// corner at c0 is too sharp to place hits by the frame (the patches' own triangles then serve).
bool quad_shape(const PolygonGrid& g, float shape[2]) {
    const auto& c = g.corners;
    const glm::dvec3 e1 = glm::dvec3(c[1]) - glm::dvec3(c[0]), e3 = glm::dvec3(c[3]) - glm::dvec3(c[0]),
                     f = glm::dvec3(c[2]) - glm::dvec3(c[0]);
    const double a = glm::dot(e1, e1), b = glm::dot(e1, e3), d = glm::dot(e3, e3);
    const double det = a * d - b * b;
    if (!(det > 1e-4 * a * d)) return false;  // sin^2 of the angle under 1e-4: under 0.6 degrees
    const double x = (glm::dot(e1, f) * d - glm::dot(e3, f) * b) / det, y = (glm::dot(e3, f) * a - glm::dot(e1, f) * b) / det;
    // a parallelogram to rounding is one: its cells then need no square root
    const bool flat = std::fabs(x - 1.0) < 1e-6 && std::fabs(y - 1.0) < 1e-6;
    shape[0] = flat ? 0.0f : float(x - 1.0);
    shape[1] = flat ? 0.0f : float(y - 1.0);
    return true;
}

// Whether pieces [q, e) of `refined` are grid g's patches, every one, in the mesher's order: each
// cell once or cut into pieces (which repeat its parent), none dropped as degenerate.
bool whole_grid(const RefinedPolygons& refined, std::size_t q, std::size_t e, const PolygonGrid& g,
                bool* cut) {
    if (g.banded || std::uint32_t(g.nu) > MF_GRID_CUTS_MAX || std::uint32_t(g.nv) > MF_GRID_CUTS_MAX) return false;
    float shape[2];
    if (g.n_corners == 4 && !quad_shape(g, shape)) return false;
    *cut = false;
    for (std::size_t k = q + 1; k < e; ++k) {
        const std::uint32_t step = refined.parent[k] - refined.parent[k - 1];
        if (step > 1) return false;
        if (step == 0) *cut = true;
    }
    // one patch, not cut: its own triangles are the polygon's
    return refined.parent[e - 1] - refined.parent[q] + 1 == g.count && (g.count > 1 || *cut);
}

// The cell table of grid g's pieces [q, e), appended to `cells`; returns where its cells start.
std::uint32_t cell_table(const RefinedPolygons& refined, std::size_t q, std::size_t e, const PolygonGrid& g,
                         std::vector<mf_u32>& cells) {
    cells.push_back(g.mirrored ? MF_CELLS_MIRRORED : 0u);
    const std::size_t at = cells.size();
    cells.resize(at + g.count, 0u);
    for (std::size_t k = q; k < e; ++k) {
        std::size_t slot = at + (refined.parent[k] - refined.parent[q]);
        const std::uint16_t path = refined.path[k];
        for (int d = 0; d < cut_depth(path); ++d) {
            if ((cells[slot] & MF_CELL_NODE) == 0u) {  // the cut's four entries, made on first need
                cells[slot] = MF_CELL_NODE | static_cast<mf_u32>(cells.size());
                cells.resize(cells.size() + 4, 0u);
            }
            slot = (cells[slot] & ~MF_CELL_NODE) + std::size_t(cut_piece(path, d));
        }
        cells[slot] = static_cast<mf_u32>(k - q);
    }
    return static_cast<std::uint32_t>(at);
}

}  // namespace

// Grid g's triangles (mf_grid_patch's kinds) and their grid records, its first patch `patch`;
// `reversed`: wound the other way from the mesher's corners, v1 and v2 swapped.
void append_grid(const PolygonGrid& g, std::uint32_t patch, bool reversed, std::uint32_t cell_at,
                 std::vector<MfTriangle>& out, std::vector<mf_u32>& table) {
    const auto& c = g.corners;
    const std::uint32_t cuts = std::uint32_t(g.nu) | (std::uint32_t(g.nv) << 14) | (reversed ? MF_GRID_SWAP : 0u);
    float shape[2] = {0.0f, 0.0f};
    if (g.n_corners == 4) quad_shape(g, shape);
    auto add = [&](std::size_t a, std::size_t b, std::size_t d, std::uint32_t kind) {
        const mf_u32 word = MF_GRID_BIT | static_cast<mf_u32>(table.size());
        MFLM_CHECK(table.size() < MF_GRID_BIT, table.size() << " words of grid records");
        table.insert(table.end(), {patch, cuts | (kind << 28), float_bits(shape[0]), float_bits(shape[1]), cell_at});
        out.push_back(reversed ? triangle(c[a], c[d], c[b], word) : triangle(c[a], c[b], c[d], word));
    };
    if (g.n_corners == 3) {
        add(0, 1, 2, MF_GRID_TRIANGLE);
        return;
    }
    add(0, 1, 2, MF_GRID_QUAD_LOW);
    add(0, 2, 3, MF_GRID_QUAD_HIGH);
}

MfTriangle patch_triangle(const PatchPolygon& p, int a, int b, int c, std::uint32_t pid) {
    return triangle(p.corners[std::size_t(a)], p.corners[std::size_t(b)], p.corners[std::size_t(c)], pid);
}

void append_hierarchy_triangles(const RefinedPolygons& refined, const std::vector<PolygonGrid>& grids,
                                std::uint32_t first_patch, int sides, std::vector<MfTriangle>& tris,
                                std::vector<mf_u32>& cells) {
    const auto& polys = refined.polys;
    for (std::size_t q = 0; q < polys.size();) {
        const std::uint32_t src = polys[q].source_polygon;
        std::size_t e = q + 1;
        while (e < polys.size() && polys[e].source_polygon == src) ++e;
        bool cut = false;
        const bool whole = src < grids.size() && whole_grid(refined, q, e, grids[src], &cut);
        const std::uint32_t cell_at = whole && cut ? cell_table(refined, q, e, grids[src], cells) : MF_NO_CELLS;
        for (int side = 0; side < sides; ++side) {
            const std::uint32_t base = first_patch + std::uint32_t(side * polys.size());
            if (whole) {
                append_grid(grids[src], base + std::uint32_t(q), grids[src].mirrored != (side == 1), cell_at, tris, cells);
                continue;
            }
            for (std::size_t k = q; k < e; ++k) {
                PatchPolygon poly = polys[k];
                if (side == 1) {  // the back side is a patch of its own, wound the other way
                    if (poly.n_corners == 3) std::swap(poly.corners[1], poly.corners[2]);
                    else std::swap(poly.corners[1], poly.corners[3]);
                }
                tris.push_back(patch_triangle(poly, 0, 1, 2, base + std::uint32_t(k)));
                if (poly.n_corners == 4) tris.push_back(patch_triangle(poly, 0, 2, 3, base + std::uint32_t(k)));
            }
        }
        q = e;
    }
}

}  // namespace mflm
