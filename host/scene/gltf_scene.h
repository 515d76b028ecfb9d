// gltf_scene.h — loads a glTF 2.0 file (.gltf or .glb) into a Scene.
#pragma once
#include <string>
#include <vector>

#include "scene/scene.h"

namespace mflm {

// Loads `path`; throws InputError naming the file and what is wrong. Non-fatal oddities
// (unsupported primitive modes, ignored features) are appended to `warnings`.
Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings = nullptr);

}  // namespace mflm
