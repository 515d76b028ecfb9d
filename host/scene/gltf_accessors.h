// gltf_accessors.h — reading a tinygltf model's accessors and buffer views, every count, offset
// and index checked against the file before anything is sized by it; failures are InputErrors
// naming the file.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tiny_gltf.h>
#include <utility>
#include <vector>

#include "util/error.h"

namespace mflm {

class GltfReader {
public:
    GltfReader(const tinygltf::Model& m, const std::string& path) : m_(m), path_(path) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(path_ + ": " + what);
    }

    // Reads accessor `index` as `ncomp` floats per element: float, or integers -- normalized
    // to [0, 1] or [-1, 1] when the accessor says so, else their values (KHR_mesh_quantization)
    // -- with a sparse accessor's substitutions applied.
    std::vector<float> floats(int index, int ncomp, const std::string& what) const {
        const auto& acc = accessor(index, what);
        if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != ncomp)
            fail(what + ": accessor " + std::to_string(index) + " has the wrong element type");
        const std::size_t csize = component_size(acc.componentType, index, what);
        const std::size_t elem = csize * std::size_t(ncomp);
        auto read = [&](const unsigned char* p, float* out) {
            for (int c = 0; c < ncomp; ++c) {
                const float v = component(p + csize * std::size_t(c), acc.componentType,
                                          acc.normalized, index, what);
                if (!std::isfinite(v))
                    fail(what + ": accessor " + std::to_string(index) +
                         " holds a NaN or infinite value");
                out[c] = v;
            }
        };
        std::vector<float> out;
        if (acc.bufferView >= 0) {
            const unsigned char* base;
            std::size_t stride;
            locate(acc.bufferView, acc.byteOffset, elem, acc.ByteStride(bufferview(acc, index, what)),
                   acc.count, index, what, &base, &stride);  // before sizing anything by the count
            out.resize(acc.count * std::size_t(ncomp));
            for (std::size_t e = 0; e < acc.count; ++e) read(base + e * stride, &out[e * std::size_t(ncomp)]);
        } else {
            // all zeros but for the sparse values; no buffer bounds the count, so bound it here
            if (acc.count > kMaxZeroElements)
                fail(what + ": sparse accessor " + std::to_string(index) + " of " +
                     std::to_string(acc.count) + " elements without a buffer view is too large");
            out.assign(acc.count * std::size_t(ncomp), 0.0f);
        }
        if (acc.sparse.isSparse) {
            const std::vector<std::uint32_t> at = sparse_indices(acc, index, what);
            const unsigned char* vals;
            std::size_t vstride;
            locate(acc.sparse.values.bufferView, std::size_t(acc.sparse.values.byteOffset), elem,
                   int(elem), at.size(), index, what + " sparse values", &vals, &vstride);
            for (std::size_t k = 0; k < at.size(); ++k) read(vals + k * vstride, &out[std::size_t(at[k]) * std::size_t(ncomp)]);
        }
        return out;
    }

    std::vector<std::uint32_t> indices(int index, const std::string& what) const {
        const auto& acc = accessor(index, what);
        if (acc.type != TINYGLTF_TYPE_SCALAR)
            fail(what + ": index accessor " + std::to_string(index) + " is not scalar");
        if (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(what + ": index accessor " + std::to_string(index) +
                 " has a component type indices cannot have");
        if (acc.sparse.isSparse || acc.bufferView < 0) {  // rare: read through the float path
            const std::vector<float> f = floats(index, 1, what);
            std::vector<std::uint32_t> out(f.size());
            for (std::size_t e = 0; e < f.size(); ++e) out[e] = static_cast<std::uint32_t>(f[e]);
            return out;
        }
        const unsigned char* base;
        std::size_t stride;
        const std::size_t csize = component_size(acc.componentType, index, what);
        locate(acc.bufferView, acc.byteOffset, csize, acc.ByteStride(bufferview(acc, index, what)),
               acc.count, index, what, &base, &stride);
        std::vector<std::uint32_t> out(acc.count);
        for (std::size_t e = 0; e < acc.count; ++e) out[e] = unsigned_at(base + e * stride, acc.componentType);
        return out;
    }

    // The bytes of buffer view `view` (a compressed stream), checked against its buffer.
    std::pair<const unsigned char*, std::size_t> view_bytes(int view, const std::string& what) const {
        const unsigned char* base;
        std::size_t stride;
        if (view < 0 || static_cast<std::size_t>(view) >= m_.bufferViews.size())
            fail(what + ": buffer view " + std::to_string(view) + " does not exist");
        const std::size_t len = m_.bufferViews[std::size_t(view)].byteLength;
        if (len == 0) fail(what + ": buffer view " + std::to_string(view) + " is empty");
        locate(view, 0, len, int(std::min<std::size_t>(len, 0x7fffffff)), 1, -1, what, &base, &stride);
        return {base, len};
    }

private:
    // elements of a sparse accessor with no buffer view (zeros but for its substitutions)
    static constexpr std::size_t kMaxZeroElements = std::size_t(1) << 26;

    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size())
            fail(what + ": accessor " + std::to_string(index) + " does not exist");
        const auto& acc = m_.accessors[static_cast<std::size_t>(index)];
        if (acc.bufferView < 0 && !acc.sparse.isSparse)
            fail(what + ": accessor " + std::to_string(index) + " has no buffer view");
        return acc;
    }

    const tinygltf::BufferView& bufferview(const tinygltf::Accessor& acc, int index,
                                           const std::string& what) const {
        if (static_cast<std::size_t>(acc.bufferView) >= m_.bufferViews.size())
            fail(what + ": accessor " + std::to_string(index) + " names a missing buffer view");
        return m_.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    }

    std::size_t component_size(int type, int index, const std::string& what) const {
        const int n = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(type));
        if (n != 1 && n != 2 && n != 4)
            fail(what + ": accessor " + std::to_string(index) + " has an unsupported component type");
        return std::size_t(n);
    }

    static std::uint32_t unsigned_at(const unsigned char* p, int type) {
        if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) return p[0];
        if (type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            std::uint16_t u;
            std::memcpy(&u, p, 2);
            return u;
        }
        std::uint32_t u;
        std::memcpy(&u, p, 4);
        return u;
    }

    float component(const unsigned char* p, int type, bool normalized, int index,
                    const std::string& what) const {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float v;
                std::memcpy(&v, p, 4);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return normalized ? p[0] / 255.0f : float(p[0]);
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const auto b = static_cast<signed char>(p[0]);
                return normalized ? std::max(b / 127.0f, -1.0f) : float(b);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t u;
                std::memcpy(&u, p, 2);
                return normalized ? u / 65535.0f : float(u);
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? std::max(v / 32767.0f, -1.0f) : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
                if (!normalized) return float(unsigned_at(p, type));
                break;
            default: break;
        }
        fail(what + ": accessor " + std::to_string(index) + " has an unsupported component type");
    }

    // a sparse accessor's element indices, each checked against its count
    std::vector<std::uint32_t> sparse_indices(const tinygltf::Accessor& acc, int index,
                                              const std::string& what) const {
        const auto& si = acc.sparse.indices;
        if (si.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            si.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            si.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(what + ": sparse accessor " + std::to_string(index) + " has bad index types");
        if (acc.sparse.count < 0 || std::size_t(acc.sparse.count) > acc.count)
            fail(what + ": sparse accessor " + std::to_string(index) + " has a bad count");
        const std::size_t n = std::size_t(acc.sparse.count);
        const std::size_t csize = component_size(si.componentType, index, what);
        const unsigned char* base;
        std::size_t stride;
        locate(si.bufferView, std::size_t(si.byteOffset), csize, int(csize), n, index,
               what + " sparse indices", &base, &stride);
        std::vector<std::uint32_t> out(n);
        for (std::size_t k = 0; k < n; ++k) {
            out[k] = unsigned_at(base + k * stride, si.componentType);
            if (out[k] >= acc.count)
                fail(what + ": sparse accessor " + std::to_string(index) + " substitutes element " +
                     std::to_string(out[k]) + " of " + std::to_string(acc.count));
        }
        return out;
    }

    // `count` elements of `elem` bytes, `stride` apart, from byte `offset` of buffer view `view`
    void locate(int view_index, std::size_t offset, std::size_t elem, int stride_in,
                std::size_t count, int index, const std::string& what,
                const unsigned char** base, std::size_t* stride) const {
        if (view_index < 0 || static_cast<std::size_t>(view_index) >= m_.bufferViews.size())
            fail(what + ": accessor " + std::to_string(index) + " names a missing buffer view");
        const auto& view = m_.bufferViews[static_cast<std::size_t>(view_index)];
        if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= m_.buffers.size())
            fail(what + ": buffer view " + std::to_string(view_index) + " names a missing buffer");
        const auto& buf = m_.buffers[static_cast<std::size_t>(view.buffer)];
        if (stride_in <= 0) fail(what + ": accessor " + std::to_string(index) + " has a bad stride");
        // every sum checked against overflow: counts and offsets come from the file
        const std::size_t len = view.byteLength, step = static_cast<std::size_t>(stride_in);
        const bool fits =
            len <= buf.data.size() && view.byteOffset <= buf.data.size() - len &&
            (count == 0 ||
             (offset <= len && elem <= len - offset && count - 1 <= (len - offset - elem) / step));
        if (!fits)
            fail(what + ": accessor " + std::to_string(index) + " reads past the end of its buffer");
        *base = buf.data.data() + view.byteOffset + offset;
        *stride = step;
    }

    const tinygltf::Model& m_;
    std::string path_;
};

}  // namespace mflm
