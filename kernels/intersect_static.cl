/* intersect_static.cl — every hit of each global line with the static scene, and which motion
   volumes the line crosses. */
#include "shared/all_hits.clh"

/* One work-item per line: global line first_line + i, or given[i] (first-shot rays). Hits are written unsorted (the host merges), at most `cap` per line;
   counts[i] is the true number, so an overflowing line is detected and redone by the host. A
   given ray keeps only the hits up to its first place past its source given_from[i]
   (mf_all_hits_wide's nearest). */
__kernel void intersect_static(__constant MfLineParams* prm, ulong first_line, uint n,
                               __global const MfWideNode* nodes, uint n_nodes,
                               __global const MfTriangle* tris, __global const uint* cells, uint cap,
                               __global MfHit* hits, __global uint* counts,
                               __global const MfMotionGroup* groups, uint n_groups,
                               __global uint* group_masks, __global const MfLine* given,
                               uint use_given, __global const uint* given_from) {
    uint i = get_global_id(0);
    if (i >= n) return;
    MfLine line;
    if (use_given) {
        line = given[i];
    } else {
        MfLineParams p = *prm;
        line = mf_global_line(&p, first_line + i);
    }

    /* one bit per motion group, ceil(n_groups / 32) words per line */
    uint n_words = (n_groups + 31u) / 32u;
    for (uint w = 0; w < n_words; ++w) {
        uint mask = 0u;
        for (uint b = 0; b < 32u && 32u * w + b < n_groups; ++b) {
            __global const MfMotionGroup* g = groups + 32u * w + b;
            float lo[3] = {g->vol_min[0], g->vol_min[1], g->vol_min[2]};
            float hi[3] = {g->vol_max[0], g->vol_max[1], g->vol_max[2]};
            if (mf_segment_meets_box(line.o, line.d, lo, hi)) mask |= 1u << b;
        }
        group_masks[(size_t)i * n_words + w] = mask;
    }

    uint count = 0u;
    if (n_nodes > 0u)
        count = mf_all_hits_wide(nodes, tris, cells, line.o, line.d, 1.0f, cap, hits + (size_t)i * cap,
                                 use_given, use_given ? given_from[i] : MF_NO_SOURCE);
    counts[i] = count;
}
