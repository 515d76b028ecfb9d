// frame_box.cpp — a motion group's world box at a frame (its triangles under the frame's
// transform, widened so the cull never loses a hit) and its per-frame tables.
#include <cmath>

#include "engine/patch_scene.h"
#include "engine/patch_scene_parts.h"
#include "util/error.h"

namespace mflm {

void check_invertible(const glm::mat4& to_world, const std::string& path, const std::string& node, int frame) {
    if (std::fabs(glm::determinant(glm::mat3(to_world))) < 1e-30f)
        throw InputError(path + ": node '" + node + "' has a singular transform at frame " + std::to_string(frame));
}

void grow_world_box(Bounds& b, const MfTriangle* first, const MfTriangle* last, const glm::mat4& to_world) {
    for (const MfTriangle* t = first; t != last; ++t)
        for (const float* v : {t->v0, t->v1, t->v2}) b.grow(glm::vec3(to_world * glm::vec4(v[0], v[1], v[2], 1.0f)));
}

Bounds widen_frame_box(Bounds b, float scale) {
    const glm::vec3 pad = 1e-5f * (b.hi - b.lo) + glm::vec3(1e-6f * scale);
    b.lo -= pad;
    b.hi += pad;
    return b;
}

Bounds frame_box(const std::vector<MfTriangle>& tris, const glm::mat4& to_world, float scale,
                 const std::string& path, const std::string& node, int frame) {
    check_invertible(to_world, path, node, frame);
    Bounds b;
    grow_world_box(b, tris.data(), tris.data() + tris.size(), to_world);
    return widen_frame_box(b, scale);
}

void push_frame_tables(MotionGroup& g, const glm::mat4& to_world, const Bounds& box) {
    g.forward.push_back(to_affine(to_world));
    g.inverse.push_back(to_affine(glm::inverse(to_world)));
    for (int a = 0; a < 3; ++a) g.frame_boxes.push_back(box.lo[a]);
    for (int a = 0; a < 3; ++a) g.frame_boxes.push_back(box.hi[a]);
}

}  // namespace mflm
