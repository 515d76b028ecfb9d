/* intersect_dynamic.cl — hits of global lines with a motion group at every frame: the line is
   moved by the frame's inverse matrix into the group's own space, and each hit is labelled with
   its frame by the slot it is written to. */
#include "shared/all_hits.clh"

/* Work-item task = (line of the batch, motion group crossed), for every frame f of this solve
   (frame frame_offset + f of the group's transform tables): the line is made once and each
   frame costs a box test unless the group's box at that frame is met. Hits go to slot
   (task * n_frames + f), at most `cap` each; counts hold the true numbers. */
__kernel void intersect_dynamic(__constant MfLineParams* prm, ulong first_line,
                                __global const MfDynamicTask* tasks, uint n_tasks,
                                uint n_frames, uint frame_offset,
                                __global const MfMotionGroup* groups,
                                __global const MfAffine* inverse, __global const float* frame_boxes,
                                __global const MfWideNode* nodes, __global const MfTriangle* tris,
                                uint cap, __global MfHit* hits, __global uint* counts,
                                __global const MfLine* given, uint use_given) {
    uint task_id = get_global_id(0);
    if (task_id >= n_tasks) return;
    MfDynamicTask task = tasks[task_id];
    MfLine line;
    if (use_given) {
        line = given[task.line];
    } else {
        MfLineParams p = *prm;
        line = mf_global_line(&p, first_line + task.line);
    }
    MfMotionGroup g = groups[task.group];
    for (uint f = 0; f < n_frames; ++f) {
        const uint fi = g.frame_base + frame_offset + f;
        const size_t slot = (size_t)task_id * n_frames + f;
        uint count = 0u;
        float lo[3] = {frame_boxes[6u * fi + 0u], frame_boxes[6u * fi + 1u], frame_boxes[6u * fi + 2u]};
        float hi[3] = {frame_boxes[6u * fi + 3u], frame_boxes[6u * fi + 4u], frame_boxes[6u * fi + 5u]};
        if (mf_segment_meets_box(line.o, line.d, lo, hi)) {
            float o[3], d[3];
            mf_apply_affine(inverse + fi, line.o, 1.0f, o);
            mf_apply_affine(inverse + fi, line.d, 0.0f, d);
            count = mf_all_hits_wide(nodes + g.node_base, tris + g.tri_base, o, d, cap, hits + slot * cap);
        }
        counts[slot] = count;
    }
}
