// contact_refine.h — patches that another surface covers in part, closer than a small gap (a lamp
// just under a ceiling, a rug on a floor, a frame on a wall), are cut where it covers them, so
// the covered and the open parts of a surface are patches of their own.
#pragma once
#include <cstdint>
#include <vector>

#include "accel/bvh.h"
#include "meshing/patch_mesher.h"

namespace mflm {

// What covers a patch: any triangle of `surfaces` within `gap` in front of it (or behind it, for
// a double-sided one), along its normal. Coplanar surfaces (a copy of the face, a box standing on
// the floor) are not in the way: they are one place to the lines already.
struct ContactTest {
    const Bvh* surfaces = nullptr;
    const std::vector<MfWideNode>* wide = nullptr;  // widen_bvh(*surfaces), the walks' hierarchy
    float gap = 0.0f;
};

struct ContactStats {
    std::size_t split = 0;  // patches cut in four
};

// How a side of a patch is covered: nowhere, all over, or in part (a patch still straddling an
// outline at the finest cut).
enum Cover : std::uint8_t { kOpen = 0, kCovered = 1, kMixed = 2 };

// The pieces of refine_contacts, in order (a polygon's pieces where it was).
struct RefinedPolygons {
    std::vector<PatchPolygon> polys;
    std::vector<std::uint8_t> cover;    // per piece: front Cover | back Cover << 2
    std::vector<std::uint32_t> parent;  // per piece: the index of the polygon it was cut from
    // per piece: where in its polygon's cuts it lies, the number of cuts (bits 0-2) and from the
    // first, each cut's piece (cut_in_four's order, two bits each from bit 3); 0: not cut
    std::vector<std::uint16_t> path;
};
// The depth and the k-th cut's piece of a RefinedPolygons::path.
inline int cut_depth(std::uint16_t path) { return path & 7; }
inline int cut_piece(std::uint16_t path, int k) { return (path >> (3 + 2 * k)) & 3; }

// Cuts every polygon of `polys` (world space) whose coverage is mixed into four (corners, uvs
// and all), again for the pieces, at most `levels` times; polygons covered all over, or nowhere,
// are kept as they are (the back's Cover is kOpen unless both_sides).
RefinedPolygons refine_contacts(const std::vector<PatchPolygon>& polys, const ContactTest& test,
                                bool both_sides, int levels, ContactStats* stats = nullptr);

}  // namespace mflm
