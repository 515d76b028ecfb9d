// device_scene.cpp — the device copy of a patch scene's hierarchies and motion.
#include "engine/device_scene.h"

#include <algorithm>
#include <cmath>

namespace mflm {
namespace {

// The boxes of each MF_FRAME_BLOCK frames' boxes (6 floats a frame) joined, appended to `out`:
// a box holding theirs, so a line that misses it misses each of them (the slab test is
// monotone in the box).
void append_block_boxes(const std::vector<float>& frame_boxes, std::vector<float>& out) {
    const std::size_t frames = frame_boxes.size() / 6;
    for (std::size_t b = 0; b < frames; b += MF_FRAME_BLOCK) {
        float box[6] = {frame_boxes[6 * b], frame_boxes[6 * b + 1], frame_boxes[6 * b + 2],
                        frame_boxes[6 * b + 3], frame_boxes[6 * b + 4], frame_boxes[6 * b + 5]};
        for (std::size_t f = b + 1; f < std::min(frames, b + MF_FRAME_BLOCK); ++f)
            for (int a = 0; a < 3; ++a) {
                box[a] = std::min(box[a], frame_boxes[6 * f + std::size_t(a)]);
                box[3 + a] = std::max(box[3 + a], frame_boxes[6 * f + 3 + std::size_t(a)]);
            }
        out.insert(out.end(), box, box + 6);
    }
}

}  // namespace

DeviceScene::DeviceScene(ClContext& c, const PatchScene& ps, const MfLineParams& line_prm)
    : prm(c, 1, CL_MEM_READ_ONLY), static_nodes(c, 1, CL_MEM_READ_ONLY),
      group_nodes(c, 1, CL_MEM_READ_ONLY), static_tris(c, 1, CL_MEM_READ_ONLY),
      group_tris(c, 1, CL_MEM_READ_ONLY), static_cells(c, 1, CL_MEM_READ_ONLY),
      group_cells(c, 1, CL_MEM_READ_ONLY), groups(c, 1, CL_MEM_READ_ONLY),
      forward(c, 1, CL_MEM_READ_ONLY), inverse(c, 1, CL_MEM_READ_ONLY),
      frame_boxes(c, 1, CL_MEM_READ_ONLY), block_boxes(c, 1, CL_MEM_READ_ONLY) {
    float extent = ps.radius;
    for (int a = 0; a < 3; ++a) extent = std::max(extent, ps.radius + std::fabs(ps.centre[a]));
    margin = 1e-5f * extent;
    prm.upload(&line_prm, 1);
    {
        const std::vector<MfWideNode> wide = widen_bvh(ps.static_bvh);
        n_static_nodes = wide.size();
        static_nodes.upload(wide);
    }
    static_tris.upload(ps.static_bvh.triangles);
    static_cells.upload(ps.static_bvh.cells);
    std::vector<MfWideNode> gnodes;
    std::vector<MfTriangle> gtris;
    std::vector<mf_u32> gcells;
    std::vector<MfAffine> fwd, inv;
    std::vector<float> boxes, blocks;
    for (std::size_t gi = 0; gi < ps.groups.size(); ++gi) {
        const MotionGroup& g = ps.groups[gi];
        MfMotionGroup mg{};
        mg.node_base = static_cast<mf_u32>(gnodes.size());
        mg.tri_base = static_cast<mf_u32>(gtris.size());
        mg.cell_base = static_cast<mf_u32>(gcells.size());
        if (g.tables >= 0) {  // a deforming mesh's group reads its first group's tables
            mg.frame_base = host_groups[std::size_t(g.tables)].frame_base;
            mg.block_base = host_groups[std::size_t(g.tables)].block_base;
        } else {
            mg.frame_base = static_cast<mf_u32>(inv.size());
            mg.block_base = static_cast<mf_u32>(blocks.size() / 6);
            append_block_boxes(g.frame_boxes, blocks);
        }
        mg.only_frame = g.only_frame < 0 ? MF_EVERY_FRAME : static_cast<mf_u32>(g.only_frame);
        for (int a = 0; a < 3; ++a) {
            mg.vol_min[a] = g.volume_min[a];
            mg.vol_max[a] = g.volume_max[a];
        }
        const std::vector<MfWideNode> wide = widen_bvh(g.bvh);
        gnodes.insert(gnodes.end(), wide.begin(), wide.end());
        gtris.insert(gtris.end(), g.bvh.triangles.begin(), g.bvh.triangles.end());
        gcells.insert(gcells.end(), g.bvh.cells.begin(), g.bvh.cells.end());
        fwd.insert(fwd.end(), g.forward.begin(), g.forward.end());
        inv.insert(inv.end(), g.inverse.begin(), g.inverse.end());
        boxes.insert(boxes.end(), g.frame_boxes.begin(), g.frame_boxes.end());
        host_groups.push_back(mg);
    }
    groups.upload(host_groups);
    group_nodes.upload(gnodes);
    group_tris.upload(gtris);
    group_cells.upload(gcells);
    forward.upload(fwd);
    inverse.upload(inv);
    frame_boxes.upload(boxes);
    block_boxes.upload(blocks);
}

}  // namespace mflm
