// baked_gltf.h — one frame of a baked scene (render/baked_scene.h) as a glTF 2.0 binary: every
// mesh node with its vertex colours as COLOR_0 under an unlit material (KHR_materials_unlit: a
// viewer shows the colours as they are), the frame's node matrices and the file's cameras.
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "animation/radiosity_animation.h"
#include "render/baked_scene.h"

namespace mflm {

struct BakedFrameNames {
    bool by_index = false;  // nodes named mflm_mesh_<i> (the view page finds them so) or the meshes' names
};

// Frame index f: `colour` holds every vertex's COLOR_0 (linear rgb in [0, 1], as glTF requires,
// the meshes' vertices in order); `radiance`, when given, every vertex's unclamped radiance, written
// as the application-specific attribute _RADIANCE (float rgb) beside it.
std::vector<unsigned char> baked_frame_glb(const RadiosityAnimation& r, const BakedScene& s, int f,
                                           const std::vector<glm::vec3>& colour, BakedFrameNames names = {},
                                           const std::vector<glm::vec3>* radiance = nullptr);

}  // namespace mflm
