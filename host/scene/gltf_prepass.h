// gltf_prepass.h — what the glTF spec allows and tinygltf 2.7 refuses, rewritten before tinygltf
// reads the file: the indices accessor of a KHR_draco_mesh_compression primitive carries no
// buffer view (its indices are in the Draco stream).
#pragma once
#include <string>
#include <vector>

namespace mflm {

// Returns the bytes to hand to tinygltf: `bytes` itself when nothing needs rewriting, else a copy
// (.gltf JSON, or a .glb with its JSON chunk rewritten). Throws InputError naming `path` for a
// .glb whose chunks are malformed.
std::vector<unsigned char> gltf_prepass(const std::vector<unsigned char>& bytes, bool binary,
                                        const std::string& path);

}  // namespace mflm
