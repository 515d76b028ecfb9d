// patch_scene_parts.h — what the two builders of a PatchScene share: rigid meshes
// (patch_scene.cpp) and deforming ones (deforming_mesh.cpp).
#pragma once
#include <cfloat>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "shared/mflm_shared.h"
#include "meshing/patch_mesher.h"
#include "scene/scene.h"

namespace mflm {

struct Bounds {
    glm::vec3 lo{FLT_MAX}, hi{-FLT_MAX};
    void grow(glm::vec3 p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    bool empty() const { return lo.x > hi.x; }
};

MfAffine to_affine(const glm::mat4& m);
// Surface area and bounds of the scene's meshes at time t (skins and morphs as their positions
// stand), and every triangle's longest edge (patch_size.cpp).
void measure(const Scene& scene, float t, double* area, Bounds* b, std::vector<float>* longest = nullptr);
// The default patch size of a scene as loaded: its skins and morphs measured at their greatest
// shapes (default_patch_size at the keys of the nodes' animation and 64 times evenly over it, at
// most 256), as they are cut. The times do not depend on the frames solved, so every part of a
// solve gets the same patches.
float posed_default_patch_size(const Scene& scene);
// The world box of triangles (in a node's space) under `to_world`, widened by a relative epsilon:
// a motion group's box is a cull, it must never lose a hit. Throws InputError naming the node and
// the frame when the transform is singular.
Bounds frame_box(const std::vector<MfTriangle>& tris, const glm::mat4& to_world, float scale,
                 const std::string& path, const std::string& node, int frame);
// frame_box in its three steps (frame_box.cpp), for boxes gathered piece by piece: the
// transform's check, the box of triangles [first, last) grown in the world, the widening.
void check_invertible(const glm::mat4& to_world, const std::string& path, const std::string& node, int frame);
void grow_world_box(Bounds& b, const MfTriangle* first, const MfTriangle* last, const glm::mat4& to_world);
Bounds widen_frame_box(Bounds b, float scale);
// Appends a frame to a motion group's per-frame tables: its transform `to_world` (and the
// inverse) and its world box.
struct MotionGroup;
void push_frame_tables(MotionGroup& g, const glm::mat4& to_world, const Bounds& box);
// The area of a patch given in a node's own space, in the world.
float world_area(const glm::mat4& to_world, PatchPolygon poly);
// The average of a texture over a patch: 4 x 4 stratified samples of its uv map (bilinear over a
// quad, barycentric over a triangle).
glm::vec3 texture_average(const Texture& tex, const PatchPolygon& poly);

// The patches of animated materials, row by row (MaterialFrames) until their frames are filled
// in: each row's material and the average of its base colour texture over the patch.
struct AnimatedRows {
    std::vector<int> material;
    std::vector<glm::vec3> texture;
};

}  // namespace mflm
