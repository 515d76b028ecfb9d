// gltf_prepass.h — what the glTF spec allows and tinygltf 2.7 refuses, rewritten before tinygltf
// reads the file: the indices accessor of a KHR_draco_mesh_compression primitive carries no
// buffer view (its indices are in the Draco stream), an EXT_meshopt_compression fallback buffer
// carries no data (its views are decoded from the compressed buffer), and a KHR_animation_pointer
// channel targets no node.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace mflm {

// A buffer that tinygltf reads as a one-byte placeholder; meshopt_views sizes and fills it.
struct PlaceholderBuffer {
    std::size_t index = 0;
    std::size_t byte_length = 0;  // as the file declares it
};

struct PrepassedGltf {
    std::vector<unsigned char> bytes;  // what to hand to tinygltf
    std::vector<PlaceholderBuffer> placeholders;
};

// `bytes` itself when nothing needs rewriting, else a copy (.gltf JSON, or a .glb with its JSON
// chunk rewritten). Throws InputError naming `path` for a .glb whose chunks are malformed.
PrepassedGltf gltf_prepass(const std::vector<unsigned char>& bytes, bool binary,
                           const std::string& path);

}  // namespace mflm
