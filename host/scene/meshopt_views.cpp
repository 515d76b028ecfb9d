// meshopt_views.cpp — EXT_meshopt_compression buffer views decoded in place with meshoptimizer.
#include "scene/meshopt_views.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <meshoptimizer.h>

#include "util/error.h"

namespace mflm {
namespace {

constexpr const char* kName = "EXT_meshopt_compression";

// The extension object of one view, checked as the extension's spec demands.
struct CompressedView {
    std::size_t buffer = 0, byte_offset = 0, byte_length = 0, byte_stride = 0, count = 0;
    std::string mode, filter = "NONE";
};

std::size_t unsigned_field(const tinygltf::Value& ext, const char* key, bool required,
                           const std::string& what) {
    if (!ext.Has(key)) {
        if (required) throw InputError(what + " lacks \"" + key + "\"");
        return 0;
    }
    const tinygltf::Value& v = ext.Get(key);
    if (!v.IsNumber() || v.GetNumberAsDouble() < 0.0 || v.GetNumberAsDouble() > 9.0e15 ||
        v.GetNumberAsDouble() != double(std::int64_t(v.GetNumberAsDouble())))
        throw InputError(what + ": \"" + key + "\" must be a non-negative integer");
    return std::size_t(v.GetNumberAsDouble());
}

CompressedView read_extension(const tinygltf::Value& ext, const tinygltf::BufferView& parent,
                              const std::string& what) {
    if (!ext.IsObject()) throw InputError(what + " is not an object");
    CompressedView c;
    c.buffer = unsigned_field(ext, "buffer", true, what);
    c.byte_offset = unsigned_field(ext, "byteOffset", false, what);
    c.byte_length = unsigned_field(ext, "byteLength", true, what);
    c.byte_stride = unsigned_field(ext, "byteStride", true, what);
    c.count = unsigned_field(ext, "count", true, what);
    if (!ext.Has("mode") || !ext.Get("mode").IsString()) throw InputError(what + " lacks \"mode\"");
    c.mode = ext.Get("mode").Get<std::string>();
    if (ext.Has("filter")) {
        if (!ext.Get("filter").IsString()) throw InputError(what + ": \"filter\" must be a string");
        c.filter = ext.Get("filter").Get<std::string>();
    }
    const std::size_t s = c.byte_stride;
    const bool indices = c.mode == "TRIANGLES" || c.mode == "INDICES";
    if (c.mode != "ATTRIBUTES" && !indices)
        throw InputError(what + ": unknown mode \"" + c.mode + "\"");
    if (c.filter != "NONE" && c.filter != "OCTAHEDRAL" && c.filter != "QUATERNION" &&
        c.filter != "EXPONENTIAL")
        throw InputError(what + ": unknown filter \"" + c.filter + "\"");
    if (c.mode == "ATTRIBUTES" && (s == 0 || s % 4 != 0 || s > 256))
        throw InputError(what + ": an ATTRIBUTES stride must be a multiple of 4 up to 256");
    if (indices && s != 2 && s != 4) throw InputError(what + ": an index stride must be 2 or 4");
    if (indices && c.filter != "NONE") throw InputError(what + ": index data takes no filter");
    if (c.mode == "TRIANGLES" && c.count % 3 != 0)
        throw InputError(what + ": a TRIANGLES count must be a multiple of 3");
    if ((c.filter == "OCTAHEDRAL" && s != 4 && s != 8) || (c.filter == "QUATERNION" && s != 8) ||
        (c.filter == "EXPONENTIAL" && s % 4 != 0))
        throw InputError(what + ": stride " + std::to_string(s) + " does not suit filter " + c.filter);
    if (parent.byteStride != 0 && std::size_t(parent.byteStride) != s)
        throw InputError(what + ": its stride differs from its buffer view's");
    if (c.count > parent.byteLength / s || c.count * s != parent.byteLength)
        throw InputError(what + ": count x stride differs from its buffer view's byteLength");
    return c;
}

// Decodes into out[0, count * stride).
void decode(const CompressedView& c, const unsigned char* src, unsigned char* out,
            const std::string& what) {
    int rc = -1;
    if (c.mode == "ATTRIBUTES")
        rc = meshopt_decodeVertexBuffer(out, c.count, c.byte_stride, src, c.byte_length);
    else if (c.mode == "TRIANGLES")
        rc = meshopt_decodeIndexBuffer(out, c.count, c.byte_stride, src, c.byte_length);
    else
        rc = meshopt_decodeIndexSequence(out, c.count, c.byte_stride, src, c.byte_length);
    if (rc != 0) throw InputError(what + ": the compressed data does not decode (corrupt or truncated)");
    if (c.filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out, c.count, c.byte_stride);
    if (c.filter == "QUATERNION") meshopt_decodeFilterQuat(out, c.count, c.byte_stride);
    if (c.filter == "EXPONENTIAL") meshopt_decodeFilterExp(out, c.count, c.byte_stride);
}

}  // namespace

void decode_meshopt_views(tinygltf::Model& model, const std::vector<PlaceholderBuffer>& placeholders,
                          const std::string& path) {
    // a placeholder is sized to the views it holds (each within the length the file declares),
    // not to the declared length: a file cannot make us allocate what it does not use
    std::vector<bool> placeholder(model.buffers.size(), false);
    std::vector<std::size_t> declared(model.buffers.size(), 0), extent(model.buffers.size(), 0);
    for (const PlaceholderBuffer& p : placeholders) {
        if (p.index >= model.buffers.size()) continue;
        placeholder[p.index] = true;
        declared[p.index] = p.byte_length;
    }
    for (std::size_t v = 0; v < model.bufferViews.size(); ++v) {
        const tinygltf::BufferView& view = model.bufferViews[v];
        if (view.buffer < 0 || std::size_t(view.buffer) >= placeholder.size() ||
            !placeholder[std::size_t(view.buffer)])
            continue;
        const std::size_t b = std::size_t(view.buffer);
        if (view.byteOffset > declared[b] || view.byteLength > declared[b] - view.byteOffset)
            throw InputError(path + ": buffer view " + std::to_string(v) + " runs past buffer " +
                             std::to_string(b) + "'s byteLength");
        extent[b] = std::max(extent[b], view.byteOffset + view.byteLength);
    }
    for (std::size_t b = 0; b < model.buffers.size(); ++b)
        if (placeholder[b]) model.buffers[b].data.assign(extent[b], 0);
    std::vector<unsigned char> scratch;
    for (std::size_t v = 0; v < model.bufferViews.size(); ++v) {
        tinygltf::BufferView& view = model.bufferViews[v];
        const std::string what = path + ": buffer view " + std::to_string(v);
        const auto it = view.extensions.find(kName);
        const bool reads_placeholder = view.buffer >= 0 && std::size_t(view.buffer) < placeholder.size() &&
                                       placeholder[std::size_t(view.buffer)];
        if (it == view.extensions.end()) {
            if (reads_placeholder)
                throw InputError(what + " reads buffer " + std::to_string(view.buffer) +
                                 ", which holds no data (no uri), without " + kName);
            continue;
        }
        const CompressedView c = read_extension(it->second, view, what + "'s " + kName);
        if (c.buffer >= model.buffers.size() || placeholder[c.buffer])
            throw InputError(what + ": the compressed data's buffer " + std::to_string(c.buffer) +
                             " does not exist or holds no data");
        const std::vector<unsigned char>& src = model.buffers[c.buffer].data;
        if (c.byte_offset > src.size() || c.byte_length > src.size() - c.byte_offset)
            throw InputError(what + ": the compressed data runs past its buffer");
        if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
            throw InputError(what + ": its buffer does not exist");
        std::vector<unsigned char>& dst = model.buffers[std::size_t(view.buffer)].data;
        if (view.byteOffset > dst.size() || view.byteLength > dst.size() - view.byteOffset)
            throw InputError(what + " runs past its buffer");
        // decoded aside first: the compressed bytes may share the destination's buffer
        scratch.resize(view.byteLength);
        decode(c, src.data() + c.byte_offset, scratch.data(), what);
        std::memcpy(dst.data() + view.byteOffset, scratch.data(), scratch.size());
    }
}

}  // namespace mflm
