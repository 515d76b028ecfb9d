// gltf_scene.h — loads a glTF 2.0 file (.gltf or .glb) into a Scene.
#pragma once
#include <string>
#include <vector>

#include "scene/scene.h"

namespace mflm {

// Loads `path`; throws InputError naming the file and what is wrong. Non-fatal oddities
// (unsupported primitive modes, ignored features) are appended to `warnings`.
Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings = nullptr);
// The same from the file's bytes (binary: .glb, else .gltf JSON); `path` names the scene in
// messages and is where relative buffer and image URIs are looked for.
Scene load_gltf_scene_from_memory(const std::vector<unsigned char>& bytes, const std::string& path,
                                  bool binary, std::vector<std::string>* warnings = nullptr);

}  // namespace mflm
