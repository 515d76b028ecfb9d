// draco_primitive.h — a KHR_draco_mesh_compression primitive decoded into positions, triangle
// indices and one optional set of texture coordinates.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace mflm {

struct DracoPrimitive {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec2> texcoords;    // empty unless a texcoord attribute was asked for
    std::vector<std::uint32_t> indices;  // three per triangle
};

// Decodes the Draco bitstream data[0, size): attribute `position_id` (the extension's POSITION
// unique id) and, when texcoord_id >= 0, that attribute as texture coordinates. Throws
// InputError naming `what` for a stream that is not a Draco triangle mesh or lacks the
// attributes.
DracoPrimitive decode_draco_primitive(const unsigned char* data, std::size_t size, int position_id,
                                      int texcoord_id, const std::string& what);

}  // namespace mflm
