// bvh.h — a binned-SAH bounding volume hierarchy over polygon and patch triangles, flattened for
// the kernels.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "shared/mflm_shared.h"

namespace mflm {

struct Bvh {
    std::vector<MfBvhNode> nodes;       // node 0 is the root; children are adjacent pairs
    std::vector<MfTriangle> triangles;  // reordered so every leaf is a contiguous range
    std::vector<mf_u32> cells;          // its grids' records and cell tables (MF_GRID_BIT)
};

// Builds over `tris` (any order). An empty input gives an empty hierarchy. One triangle a leaf
// (max_leaf 1) was the fastest all-hits traversal on the furnished rooms of bench_embree: 5.7
// triangles tested a line against 69 with 4, and 1.3x the lines per second. Large subtrees are
// built on up to twice `threads` threads (0: the cores); the hierarchy is the same for any number.
Bvh build_bvh(const std::vector<MfTriangle>& tris, unsigned max_leaf = 1, unsigned threads = 0);

// The 8-wide hierarchy the kernels traverse, over the same (reordered) triangles: each wide node
// takes the binary node's descendants down to eight, opening the largest box first.
std::vector<MfWideNode> widen_bvh(const Bvh& bvh);

// The C++ reference for the kernels: every hit of the segment o + t d (t in [0,1]), unsorted,
// by plain recursion over the same hierarchy with the same triangle test.
void reference_all_hits(const Bvh& bvh, const float o[3], const float d[3],
                        std::vector<MfHit>& out);

// A region of space: the box [bmin, bmax] cut by the slab lo <= (x - ref) . v <= hi.
struct BoxSlab {
    float bmin[3], bmax[3];
    float ref[3], v[3];
    float lo, hi;
};
// The triangles that may meet the region, appended to `out` as indices into `tris`: those whose
// bounding box (widened by a few ulps) meets the box and whose corners lie on both sides of
// neither slab plane (touching counts), found by walking the 8-wide hierarchy `nodes`
// (widen_bvh's, over `tris`) eight boxes at a time. A segment inside the region can only hit one
// of them; the list is a set (its order is the walk's).
void triangles_may_meet(const std::vector<MfWideNode>& nodes, const std::vector<MfTriangle>& tris,
                        const BoxSlab& region, std::vector<std::uint32_t>& out);

}  // namespace mflm
