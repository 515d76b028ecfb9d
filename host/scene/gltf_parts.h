// gltf_parts.h — the parts of the glTF loader that gltf_scene.cpp calls: materials and textures
// (gltf_materials.cpp), meshes with their morph targets blended (gltf_meshes.cpp), animations
// (gltf_animations.cpp).
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <tiny_gltf.h>

#include "scene/gltf_accessors.h"
#include "scene/scene.h"

namespace mflm {

using Warn = std::function<void(const std::string&)>;

inline glm::vec3 vec3_or(const std::vector<double>& v, glm::vec3 def) {
    return v.size() >= 3 ? glm::vec3(float(v[0]), float(v[1]), float(v[2])) : def;
}

// Every material: diffuse reflectance (base colour x (1 - metallic)), emission (emissive x
// KHR_materials_emissive_strength), sides, the base colour texture and its transform.
void read_materials(const tinygltf::Model& model, const GltfReader& rd, Scene& scene, const Warn& warn);
// Every texture, decoded from sRGB to linear, with its sampler's wrap modes.
void read_textures(const tinygltf::Model& model, const GltfReader& rd, Scene& scene);
// Every animation channel the engine reads into scene.channels (after the nodes, lights and
// materials: pointers name them); the others are warned about, each once.
void read_animations(const tinygltf::Model& model, const GltfReader& rd, Scene& scene, const Warn& warn);
// Mesh i with its morph targets blended at `weights` (the mesh's default weights, or a node's
// own): POSITION plus the weighted targets' displacements.
Mesh build_mesh(const tinygltf::Model& model, const GltfReader& rd, const Scene& scene,
                const Warn& warn, std::size_t i, const std::vector<double>& weights);

}  // namespace mflm
