// gltf_scene.h — loads a glTF 2.0 file (.gltf or .glb) into a Scene.
#pragma once
#include <string>
#include <vector>

#include "scene/scene.h"

namespace mflm {

// Loads `path`; throws InputError naming the file and what is wrong (a required extension mflm
// does not implement among it). Non-fatal oddities (unsupported primitive modes, ignored
// features and extensions) are appended to `warnings`. `scene_choice` picks the glTF scene shown
// (an index or a name; empty: the file's default scene); nodes outside it are left out.
Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings = nullptr,
                      const std::string& scene_choice = "");
// The same from the file's bytes (binary: .glb, else .gltf JSON); `path` names the scene in
// messages and is where relative buffer and image URIs are looked for.
Scene load_gltf_scene_from_memory(const std::vector<unsigned char>& bytes, const std::string& path,
                                  bool binary, std::vector<std::string>* warnings = nullptr,
                                  const std::string& scene_choice = "");

}  // namespace mflm
