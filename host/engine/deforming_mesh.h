// deforming_mesh.h — a skinned or morphed node whose shape changes over the frames: cut once
// into patches that move with its triangles (meshing/triangle_grid.h), then at every frame its
// shape as a motion group of its own, met at that frame only, all sharing the node's patches,
// whose corners and areas are kept per frame (PatchScene::deformed).
#pragma once
#include <vector>

#include "engine/patch_scene.h"
#include "engine/patch_scene_parts.h"

namespace mflm {

// The deforming nodes' corners and areas, frame by frame, until finish_deformed lays them out.
struct DeformedRows {
    std::vector<std::vector<glm::vec3>> corners;  // [kept frame]: 3 per row
    std::vector<std::vector<float>> area;         // [kept frame]: 1 per row
};

// Node n's patches (its pose at each frame of `frames` from Scene::posed_positions), appended to
// ps with its mesh entry; `all` grows by every frame's box. The cuts and the patches' greatest
// areas are every frame's, but corners, areas and a motion group each are made for the frames
// `kept` (within `frames`) alone: a part of a long animation holds its own frames' shapes only.
// `scale` is the scene's extent, local_patch the patch size in the node's own space.
void add_deforming_node(const Scene& scene, std::size_t n, const FrameRange& frames, const FrameRange& kept,
                        const std::vector<std::vector<glm::mat4>>& world, float scale, float local_patch,
                        PatchScene& ps, AnimatedRows& animated, DeformedRows& rows, Bounds& all);

// ps.deformed from the rows gathered.
void finish_deformed(const DeformedRows& rows, PatchScene& ps);

}  // namespace mflm
