// device_scene.h — the scene as the intersection kernels read it, copied to the device once per
// pass: the line space, the static hierarchy (widened) and its triangles, and every motion
// group's hierarchy, triangles, motion volume and per-frame transforms and boxes, concatenated.
#pragma once
#include <cstddef>
#include <vector>

#include "cl/cl_context.h"
#include "engine/patch_scene.h"

namespace mflm {

struct DeviceScene {
    DeviceScene(ClContext& cl, const PatchScene& ps, const MfLineParams& prm);

    DeviceBuffer<MfLineParams> prm;
    DeviceBuffer<MfWideNode> static_nodes, group_nodes;
    std::size_t n_static_nodes = 0;
    DeviceBuffer<MfTriangle> static_tris, group_tris;
    DeviceBuffer<mf_u32> static_cells, group_cells;  // tables of grid records and cell tables
    DeviceBuffer<MfMotionGroup> groups;  // each group's bases into the concatenated tables
    DeviceBuffer<MfAffine> forward, inverse;  // [group frame_base + frame]
    DeviceBuffer<float> frame_boxes;          // [group frame_base + frame][6]
    DeviceBuffer<float> block_boxes;          // [group block_base + frame / MF_FRAME_BLOCK][6]
    std::vector<MfMotionGroup> host_groups;
    // bundles: world distance by which candidate cells are widened (rounding moves a line or a
    // projected vertex by a few ulps of the coordinates; the exact test then decides, so the
    // margin only has to exceed that)
    float margin = 0.0f;
};

}  // namespace mflm
