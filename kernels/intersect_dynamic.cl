/* intersect_dynamic.cl — hits of global lines with a motion group at every frame: the line is
   moved by the frame's inverse matrix into the group's own space, and each hit is appended with
   its frame label. */
#include "shared/all_hits.clh"
#include "shared/frame_hits.clh"

/* Whether two affine transforms are the same to the bit (a group at rest between two frames). */
inline bool mf_same_affine(__global const MfAffine* a, __global const MfAffine* b) {
    for (int i = 0; i < 12; ++i)
        if (as_uint(a->m[i]) != as_uint(b->m[i])) return false;
    return true;
}

/* Work-item task = (line of the batch, motion group crossed), for every frame f of this solve
   (a given ray with a frame of its own, use_given MF_GIVEN_EACH_AT_ITS_FRAME: that frame only)
   (frame frame_offset + f of the group's transform tables): the line is made once and each
   frame costs a box test unless the group's box at that frame is met. A met frame's hits are
   traversed into the work-item's own `cap` slots of `scratch` (one cache line, reused frame after
   frame), gathered privately (MF_DYN_PENDING) and appended to `out` as (task, frame, hit) behind
   the counter n_out: a hit costs one write to a compact buffer instead of a slot per
   (task, frame) scattered over megabytes, and a task mostly one atomic. A frame whose transform
   is the last traversed frame's to the bit (the group at rest) takes that frame's hits again
   without traversing: an object that stops costs a comparison per frame, not a traversal. A frame with more than
   `cap` hits appends one MF_OVERFLOW_SLOT record with the true count. Entries past `capacity` are
   not written; n_out still counts them, so the host can grow the buffer and launch again. A
   given ray is met up to given_reach[line] only (boxes beyond it are not entered), and at each
   frame only up to its first place past its source given_from[line] (mf_all_hits_wide's nearest). */
__kernel void intersect_dynamic(__constant MfLineParams* prm, ulong first_line,
                                __global const MfDynamicTask* tasks, uint n_tasks,
                                uint n_frames, uint frame_offset,
                                __global const MfMotionGroup* groups,
                                __global const MfAffine* inverse, __global const float* frame_boxes,
                                __global const float* block_boxes,
                                __global const MfWideNode* nodes, __global const MfTriangle* tris,
                                __global const uint* cells, uint cap, __global MfHit* scratch, uint capacity,
                                __global MfFrameHit* out, __global uint* n_out,
                                __global const MfLine* given, uint use_given,
                                __global const uint* given_frame, __global const float* given_reach,
                                __global const uint* given_from) {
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
    __global MfHit* mine = scratch + (size_t)task_id * cap;
    MfFrameHit pending[MF_DYN_PENDING];
    uint n_pending = 0u;
    uint f_begin = 0u, f_end = n_frames;
    if (use_given == MF_GIVEN_EACH_AT_ITS_FRAME && given_frame[task.line] != MF_EVERY_FRAME) {
        f_begin = min(given_frame[task.line], n_frames);
        f_end = min(f_begin + 1u, n_frames);
    }
    if (g.only_frame != MF_EVERY_FRAME) {  /* a deforming mesh's group of one frame of the range */
        const uint own = g.only_frame >= frame_offset ? g.only_frame - frame_offset : n_frames;
        f_begin = max(f_begin, min(own, n_frames));
        f_end = min(f_end, min(own + 1u, n_frames));
    }
    /* a given ray's hits matter up to its first static place past its source (LineBatcher) */
    const float reach = use_given ? given_reach[task.line] : 1.0f;
    const uint source = use_given ? given_from[task.line] : MF_NO_SOURCE;
    uint traversed = 0xffffffffu, traversed_count = 0u;  /* the last frame traversed, its hits */
    /* the frame boxes are culls (widened: frame_box), so the slab test by the reciprocals, made
       once for all the frames, may round as it likes */
    const float inv_d[3] = {1.0f / line.d[0], 1.0f / line.d[1], 1.0f / line.d[2]};
    for (uint f = f_begin; f < f_end; ++f) {
        /* a block of frames whose joined box the line misses is skipped whole */
        const uint gf = frame_offset + f;
        if (f == f_begin || gf % MF_FRAME_BLOCK == 0u) {
            __global const float* bb = block_boxes + 6u * (g.block_base + gf / MF_FRAME_BLOCK);
            if (!mf_line_part_meets_node(line.o, inv_d, bb, bb + 3u, reach)) {
                f = min(f_end, (gf / MF_FRAME_BLOCK + 1u) * MF_FRAME_BLOCK - frame_offset) - 1u;
                continue;
            }
        }
        const uint fi = g.frame_base + gf;
        if (!mf_line_part_meets_node(line.o, inv_d, frame_boxes + 6u * fi, frame_boxes + 6u * fi + 3u, reach))
            continue;
        uint count = traversed_count;
        if (traversed == 0xffffffffu || !mf_same_affine(inverse + fi, inverse + traversed)) {
            float o[3], d[3];
            mf_apply_affine(inverse + fi, line.o, 1.0f, o);
            mf_apply_affine(inverse + fi, line.d, 0.0f, d);
            count = mf_all_hits_wide(nodes + g.node_base, tris + g.tri_base, cells + g.cell_base, o, d, reach, cap,
                                     mine, use_given, source);
            traversed = fi;
            traversed_count = count;
        }
        if (count == 0u) continue;
        const uint k = count > cap ? 1u : count;
        if (n_pending + k > MF_DYN_PENDING) {
            mf_append_frame_hits(pending, n_pending, capacity, out, n_out);
            n_pending = 0u;
        }
        if (count > cap) {
            pending[n_pending].slot = task_id | MF_OVERFLOW_SLOT;
            pending[n_pending].frame = f;
            pending[n_pending].hit.t = 0.0f;
            pending[n_pending].hit.patch_side = count;
            n_pending += 1u;
            continue;
        }
        for (uint h = 0; h < count; ++h) {
            pending[n_pending].slot = task_id;
            pending[n_pending].frame = f;
            pending[n_pending].hit = mine[h];
            n_pending += 1u;
        }
    }
    mf_append_frame_hits(pending, n_pending, capacity, out, n_out);
}
