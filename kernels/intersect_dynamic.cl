/* intersect_dynamic.cl — hits of global lines with a motion group at every frame: the line is
   moved by the frame's inverse matrix into the group's own space, and each hit is labelled with
   its frame by the slot it is written to. */
#include "shared/mflm_shared.h"

/* Work-item (task, frame): task = (line of the batch, motion group crossed). Frame f of this solve
   is frame frame_offset + f of the group's transform tables. Hits go to slot (task * n_frames + f),
   at most `cap` each; counts hold the true numbers. */
__kernel void intersect_dynamic(__constant MfLineParams* prm, ulong first_line,
                                __global const MfDynamicTask* tasks, uint n_tasks,
                                uint n_frames, uint frame_offset,
                                __global const MfMotionGroup* groups,
                                __global const MfAffine* inverse, __global const float* frame_boxes,
                                __global const MfBvhNode* nodes, __global const MfTriangle* tris,
                                uint cap, __global MfHit* hits, __global uint* counts,
                                __global const MfLine* given, uint use_given) {
    uint task_id = get_global_id(0);
    uint f = get_global_id(1);
    if (task_id >= n_tasks || f >= n_frames) return;
    MfDynamicTask task = tasks[task_id];
    MfLine line;
    if (use_given) {
        line = given[task.line];
    } else {
        MfLineParams p = *prm;
        line = mf_global_line(&p, first_line + task.line);
    }
    MfMotionGroup g = groups[task.group];
    uint fi = g.frame_base + frame_offset + f;
    size_t slot = (size_t)task_id * n_frames + f;

    uint count = 0u;
    float lo[3] = {frame_boxes[6u * fi + 0u], frame_boxes[6u * fi + 1u], frame_boxes[6u * fi + 2u]};
    float hi[3] = {frame_boxes[6u * fi + 3u], frame_boxes[6u * fi + 4u], frame_boxes[6u * fi + 5u]};
    if (mf_segment_meets_box(line.o, line.d, lo, hi)) {
        float o[3], d[3];
        mf_apply_affine(inverse + fi, line.o, 1.0f, o);
        mf_apply_affine(inverse + fi, line.d, 0.0f, d);
        MfLinePrep lp = mf_prepare_line(o, d);
        float inv_d[3] = {1.0f / d[0], 1.0f / d[1], 1.0f / d[2]};
        __global const MfBvhNode* gnodes = nodes + g.node_base;
        __global const MfTriangle* gtris = tris + g.tri_base;
        __global MfHit* out = hits + slot * cap;
        uint stack[MF_BVH_STACK];
        int sp = 0;
        stack[sp++] = 0u;
        while (sp > 0) {
            __global const MfBvhNode* nd = gnodes + stack[--sp];
            if (!mf_line_meets_node(o, inv_d, nd->bmin, nd->bmax)) continue;
            if (nd->count == 0u) {
                stack[sp++] = nd->child_or_first;
                stack[sp++] = nd->child_or_first + 1u;
                continue;
            }
            for (uint k = 0; k < nd->count; ++k) {
                __global const MfTriangle* tr = gtris + nd->child_or_first + k;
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
    counts[slot] = count;
}
