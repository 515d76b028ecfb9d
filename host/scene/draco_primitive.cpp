// draco_primitive.cpp — Draco (libdraco) bitstreams of glTF primitives into plain arrays.
#include "scene/draco_primitive.h"

#include <cmath>
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>

#include "util/error.h"

namespace mflm {

DracoPrimitive decode_draco_primitive(const unsigned char* data, std::size_t size, int position_id,
                                      int texcoord_id, const std::string& what) {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok())
        throw InputError(what + ": the Draco data cannot be decoded (" +
                         decoded.status().error_msg_string() + ")");
    const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
    auto attribute = [&](int id, int components, const char* name) {
        const draco::PointAttribute* a =
            id >= 0 ? mesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(id)) : nullptr;
        if (!a) throw InputError(what + ": the Draco data has no " + name + " attribute " + std::to_string(id));
        if (a->num_components() < components)
            throw InputError(what + ": the Draco " + name + " attribute has " +
                             std::to_string(int(a->num_components())) + " components");
        return a;
    };
    DracoPrimitive out;
    const std::size_t points = mesh->num_points();
    const draco::PointAttribute* pos = attribute(position_id, 3, "POSITION");
    out.positions.resize(points);
    for (std::size_t p = 0; p < points; ++p) {
        float v[3];
        if (!pos->ConvertValue<float, 3>(pos->mapped_index(draco::PointIndex(std::uint32_t(p))), v) ||
            !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
            throw InputError(what + ": a Draco position is not a finite number");
        out.positions[p] = glm::vec3(v[0], v[1], v[2]);
    }
    if (texcoord_id >= 0) {
        const draco::PointAttribute* uv = attribute(texcoord_id, 2, "TEXCOORD");
        out.texcoords.resize(points);
        for (std::size_t p = 0; p < points; ++p) {
            float v[2];
            if (!uv->ConvertValue<float, 2>(uv->mapped_index(draco::PointIndex(std::uint32_t(p))), v))
                throw InputError(what + ": a Draco texture coordinate cannot be read");
            out.texcoords[p] = glm::vec2(v[0], v[1]);
        }
    }
    out.indices.reserve(std::size_t(mesh->num_faces()) * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh->face(f);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = face[k].value();
            if (i >= points) throw InputError(what + ": a Draco face names a missing point");
            out.indices.push_back(i);
        }
    }
    return out;
}

}  // namespace mflm
