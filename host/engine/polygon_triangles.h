// polygon_triangles.h — the triangles a hierarchy holds for a primitive's patches: a polygon whose
// grid of patches is whole (no patch dropped; cells cut by the contact refinement are in its cell
// table) as its own one or two triangles, a hit's place giving its patch; the patches' own
// triangles for a polygon whose grid is not whole, or of one patch, or of a frame too flat to
// place a hit in.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/contact_refine.h"
#include "meshing/patch_mesher.h"
#include "shared/mflm_shared.h"

namespace mflm {

// A patch's own triangle (corners a, b, c of p), every hit on patch pid.
MfTriangle patch_triangle(const PatchPolygon& p, int a, int b, int c, std::uint32_t pid);

// Grid g's one or two triangles (mf_grid_patch's kinds: a hit's place gives its patch, the first
// one `patch`, cut pieces by the cell table at cell_at or MF_NO_CELLS) appended to `out`, their
// grid records to `table`; `reversed`: wound the other way from g's corners, v1 and v2 swapped.
void append_grid(const PolygonGrid& g, std::uint32_t patch, bool reversed, std::uint32_t cell_at,
                 std::vector<MfTriangle>& out, std::vector<mf_u32>& table);

// Appends the triangles of `refined` (the pieces of a primitive's polygons, whose grids `grids`
// are indexed by PatchPolygon::source_polygon) to `tris`, and the cell tables they need to
// `cells`: piece q is patch first_patch + q; with two sides, also patch first_patch + pieces + q
// on the back, wound the other way.
void append_hierarchy_triangles(const RefinedPolygons& refined, const std::vector<PolygonGrid>& grids,
                                std::uint32_t first_patch, int sides, std::vector<MfTriangle>& tris,
                                std::vector<mf_u32>& cells);

}  // namespace mflm
