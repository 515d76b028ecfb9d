/* intersect_static.cl — every hit of each global line with the static scene, and which motion
   volumes the line crosses. */
#include "shared/mflm_shared.h"

/* One work-item per line: global line first_line + i, or given[i] (first-shot rays). Hits are written unsorted (the host merges), at most `cap` per line;
   counts[i] is the true number, so an overflowing line is detected and redone by the host. */
__kernel void intersect_static(__constant MfLineParams* prm, ulong first_line, uint n,
                               __global const MfBvhNode* nodes, uint n_nodes,
                               __global const MfTriangle* tris, uint cap,
                               __global MfHit* hits, __global uint* counts,
                               __global const MfMotionGroup* groups, uint n_groups,
                               __global uint* group_masks, __global const MfLine* given,
                               uint use_given) {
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
    if (n_nodes > 0u) {
        MfLinePrep lp = mf_prepare_line(line.o, line.d);
        float inv_d[3] = {1.0f / line.d[0], 1.0f / line.d[1], 1.0f / line.d[2]};
        uint stack[MF_BVH_STACK];
        int sp = 0;
        stack[sp++] = 0u;
        __global MfHit* out = hits + (size_t)i * cap;
        while (sp > 0) {
            __global const MfBvhNode* nd = nodes + stack[--sp];
            if (!mf_line_meets_node(line.o, inv_d, nd->bmin, nd->bmax)) continue;
            if (nd->count == 0u) {
                stack[sp++] = nd->child_or_first;
                stack[sp++] = nd->child_or_first + 1u;
                continue;
            }
            for (uint k = 0; k < nd->count; ++k) {
                __global const MfTriangle* tr = tris + nd->child_or_first + k;
                float v0[3] = {tr->v0[0], tr->v0[1], tr->v0[2]};
                float v1[3] = {tr->v1[0], tr->v1[1], tr->v1[2]};
                float v2[3] = {tr->v2[0], tr->v2[1], tr->v2[2]};
                float t;
                int front;
                if (mf_intersect_triangle(&lp, v0, v1, v2, &t, &front)) {
                    if (count < cap) {
                        out[count].t = t;
                        out[count].patch_side = tr->patch | (front ? MF_FRONT_BIT : 0u);
                    }
                    count += 1u;
                }
            }
        }
    }
    counts[i] = count;
}
