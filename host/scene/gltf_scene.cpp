// gltf_scene.cpp — tinygltf → Scene: node hierarchy, meshes, materials, animation, cameras, with
// every accessor checked before it is read.
#include "scene/gltf_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "io/binary_file.h"
#include "scene/draco_primitive.h"
#include "scene/gltf_prepass.h"
#include "util/error.h"

namespace mflm {
namespace {

class Reader {
public:
    Reader(const tinygltf::Model& m, const std::string& path) : m_(m), path_(path) {}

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

glm::vec3 vec3_or(const std::vector<double>& v, glm::vec3 def) {
    return v.size() >= 3 ? glm::vec3(float(v[0]), float(v[1]), float(v[2])) : def;
}

// The scene's origin (Scene::origin): the centre of its box at rest, composed in double, when the
// box lies farther from the file's origin than 8 of its diagonals (float coordinates there would
// keep under 3 bits fewer than at the centre); rounded to floats, so that positions stored as
// floats near it are moved exactly. Else 0: the file's own coordinates.
glm::dvec3 far_origin(const Scene& scene) {
    const std::vector<glm::dmat4> world = scene.world_matrices_double(0.0f);
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const int mi = scene.nodes[n].mesh;
        if (mi < 0) continue;
        for (const auto& prim : scene.meshes[std::size_t(mi)].primitives)
            for (const glm::vec3& p : prim.positions) {
                const glm::dvec3 w(world[n] * glm::dvec4(glm::dvec3(p), 1.0));
                lo = glm::min(lo, w);
                hi = glm::max(hi, w);
            }
    }
    if (!(lo.x <= hi.x)) return glm::dvec3(0.0);
    const glm::dvec3 centre = 0.5 * (lo + hi);
    const double far = std::max({std::fabs(centre.x), std::fabs(centre.y), std::fabs(centre.z)});
    if (!std::isfinite(far) || !(far > 8.0 * glm::length(hi - lo))) return glm::dvec3(0.0);
    return glm::dvec3(glm::vec3(centre));
}

}  // namespace

Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings,
                      const std::string& scene_choice) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path + ": no such scene file");
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".glb" && ext != ".gltf")
        throw InputError(path + ": not a glTF file (expected .gltf or .glb)");
    return load_gltf_scene_from_memory(read_whole_file(path, "scene file"), path, ext == ".glb",
                                       warnings, scene_choice);
}

Scene load_gltf_scene_from_memory(const std::vector<unsigned char>& bytes, const std::string& path,
                                  bool binary, std::vector<std::string>* warnings,
                                  const std::string& scene_choice) {
    auto warn = [&](const std::string& w) {
        if (warnings) warnings->push_back(path + ": " + w);
    };
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, wrn;
    const std::string base_dir = std::filesystem::path(path).parent_path().string();
    if (bytes.size() > 0xffffffffu) throw InputError(path + ": the scene file is over 4 GiB");
    const std::vector<unsigned char> input = gltf_prepass(bytes, binary, path);
    const auto size = static_cast<unsigned int>(input.size());
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &wrn, input.data(), size, base_dir)
               : loader.LoadASCIIFromString(&model, &err, &wrn,
                                            reinterpret_cast<const char*>(input.data()), size,
                                            base_dir);
    if (!ok) {
        if (err.empty()) err = "could not be parsed";
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        for (auto& ch : err) if (ch == '\n') ch = ';';
        throw InputError(path + ": invalid glTF: " + err);
    }
    Reader rd(model, path);
    // Extensions: a required one we do not implement means the file cannot be read right (the
    // glTF spec: refuse it); one only used is ignored with a word.
    auto implemented = [](const std::string& e) {
        return e == "KHR_materials_emissive_strength" || e == "KHR_mesh_quantization" ||
               e == "KHR_texture_transform" || e == "KHR_draco_mesh_compression";
    };
    for (const auto& e : model.extensionsRequired)
        if (!implemented(e))
            rd.fail("requires the glTF extension " + e + ", which mflm does not implement");
    for (const auto& e : model.extensionsUsed)
        if (!implemented(e)) warn("uses the glTF extension " + e + ", which mflm ignores");

    Scene scene;
    scene.path = path;
    scene.name = std::filesystem::path(path).stem().string();
    scene.content_hash = fnv1a(bytes.data(), bytes.size());

    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const auto& gm = model.materials[i];
        Material mat;
        mat.name = gm.name.empty() ? "material" + std::to_string(i) : gm.name;
        mat.reflectance = vec3_or(gm.pbrMetallicRoughness.baseColorFactor, glm::vec3(1.0f));
        // the metallic workflow: a metal reflects specularly, so the diffuse part is
        // baseColor x (1 - metallic) (metallicFactor defaults to 1 in glTF)
        const double metallic = gm.pbrMetallicRoughness.metallicFactor;
        if (!std::isfinite(metallic) || metallic < 0.0 || metallic > 1.0)
            rd.fail("material '" + mat.name + "': metallicFactor must lie in [0, 1]");
        if (gm.pbrMetallicRoughness.metallicRoughnessTexture.index >= 0)
            warn("material '" + mat.name + "': metallicRoughnessTexture is not read; metallic "
                 "is metallicFactor (" + std::to_string(metallic) + ")");
        glm::vec3 le = vec3_or(gm.emissiveFactor, glm::vec3(0.0f));
        float strength = 1.0f;
        auto it = gm.extensions.find("KHR_materials_emissive_strength");
        if (it != gm.extensions.end() && it->second.Has("emissiveStrength"))
            strength = static_cast<float>(it->second.Get("emissiveStrength").GetNumberAsDouble());
        if (!std::isfinite(strength) || strength < 0.0f)
            rd.fail("material '" + mat.name + "': emissiveStrength must be finite and >= 0");
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(mat.reflectance[c]) || mat.reflectance[c] < 0.0f ||
                mat.reflectance[c] > 1.0f)
                rd.fail("material '" + mat.name + "': baseColorFactor must lie in [0, 1]");
            if (!std::isfinite(le[c]) || le[c] < 0.0f)
                rd.fail("material '" + mat.name + "': emissiveFactor must be finite and >= 0");
        }
        mat.emission = glm::pi<float>() * le * strength;
        mat.reflectance *= float(1.0 - metallic);
        mat.double_sided = gm.doubleSided;
        const auto& tex = gm.pbrMetallicRoughness.baseColorTexture;
        if (tex.index >= 0) {
            if (tex.index >= int(model.textures.size()))
                rd.fail("material '" + mat.name + "': texture " + std::to_string(tex.index) +
                        " does not exist");
            mat.base_color_texture = tex.index;
            mat.base_color_texcoord = tex.texCoord;
            auto tt = tex.extensions.find("KHR_texture_transform");
            if (tt != tex.extensions.end()) {
                const tinygltf::Value& v = tt->second;
                auto number = [&](const tinygltf::Value& x) {
                    const double d = x.IsNumber() ? x.GetNumberAsDouble() : 0.0;
                    if (!x.IsNumber() || !std::isfinite(d))
                        rd.fail("material '" + mat.name + "': KHR_texture_transform holds a "
                                "value that is not a finite number");
                    return float(d);
                };
                auto pair = [&](const char* key, glm::vec2 def) {
                    if (!v.Has(key)) return def;
                    const tinygltf::Value& a = v.Get(key);
                    if (!a.IsArray() || a.ArrayLen() != 2)
                        rd.fail("material '" + mat.name + "': KHR_texture_transform " + key +
                                " is not two numbers");
                    return glm::vec2(number(a.Get(0)), number(a.Get(1)));
                };
                mat.uv_offset = pair("offset", glm::vec2(0.0f));
                mat.uv_scale = pair("scale", glm::vec2(1.0f));
                if (v.Has("rotation")) mat.uv_rotation = number(v.Get("rotation"));
                if (v.Has("texCoord")) mat.base_color_texcoord = int(number(v.Get("texCoord")));
            }
        }
        scene.materials.push_back(mat);
    }

    // textures: decoded by tinygltf; baseColor is sRGB-encoded, the reflectance is linear
    for (std::size_t i = 0; i < model.textures.size(); ++i) {
        const auto& gt = model.textures[i];
        Texture t;
        if (gt.source < 0 || gt.source >= int(model.images.size()))
            rd.fail("texture " + std::to_string(i) + " has no image");
        const auto& img = model.images[std::size_t(gt.source)];
        if (img.width <= 0 || img.height <= 0 || img.image.empty() || img.component < 1)
            rd.fail("texture " + std::to_string(i) + ": image '" + img.uri + "' could not be read");
        if (img.bits != 8 && img.bits != 16)
            rd.fail("texture " + std::to_string(i) + ": images of " + std::to_string(img.bits) +
                    " bits are not supported");
        t.width = img.width;
        t.height = img.height;
        t.rgb.resize(std::size_t(t.width) * std::size_t(t.height) * 3);
        const std::size_t bpc = img.bits == 16 ? 2 : 1, comp = std::size_t(img.component);
        if (img.image.size() < std::size_t(t.width) * std::size_t(t.height) * comp * bpc)
            rd.fail("texture " + std::to_string(i) + ": the image data is short");
        auto srgb_to_linear = [](float c) {
            return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
        };
        for (std::size_t px = 0; px < std::size_t(t.width) * std::size_t(t.height); ++px)
            for (std::size_t c = 0; c < 3; ++c) {
                const std::size_t ch = std::min(c, comp >= 3 ? c : std::size_t(0));
                const std::size_t at = (px * comp + ch) * bpc;
                float v = bpc == 2 ? float(img.image[at] | (img.image[at + 1] << 8)) / 65535.0f
                                   : float(img.image[at]) / 255.0f;
                t.rgb[px * 3 + c] = srgb_to_linear(v);
            }
        if (gt.sampler >= 0 && gt.sampler < int(model.samplers.size())) {
            auto mode = [](int w) {
                return w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE ? Wrap::Clamp
                       : w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? Wrap::Mirror
                                                                   : Wrap::Repeat;
            };
            t.wrap_s = mode(model.samplers[std::size_t(gt.sampler)].wrapS);
            t.wrap_t = mode(model.samplers[std::size_t(gt.sampler)].wrapT);
        }
        scene.textures.push_back(std::move(t));
    }

    // A mesh with its morph targets blended at `weights` (the mesh's default weights, or a
    // node's own): POSITION plus the weighted targets' displacements.
    auto build_mesh = [&](std::size_t i, const std::vector<double>& weights) {
        const auto& gmesh = model.meshes[i];
        Mesh mesh;
        mesh.name = gmesh.name.empty() ? "mesh" + std::to_string(i) : gmesh.name;
        for (std::size_t p = 0; p < gmesh.primitives.size(); ++p) {
            const auto& gp = gmesh.primitives[p];
            std::string what = "mesh '" + mesh.name + "' primitive " + std::to_string(p);
            int mode = gp.mode < 0 ? TINYGLTF_MODE_TRIANGLES : gp.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                warn(what + ": points and lines carry no area; skipped");
                continue;
            }
            const Material* textured =
                gp.material >= 0 && gp.material < static_cast<int>(scene.materials.size()) &&
                        scene.materials[std::size_t(gp.material)].base_color_texture >= 0
                    ? &scene.materials[std::size_t(gp.material)]
                    : nullptr;
            const std::string uv_name =
                textured ? "TEXCOORD_" + std::to_string(textured->base_color_texcoord) : "";
            // where the vertices come from: a Draco bitstream, or the accessors
            std::vector<float> pos, uv;
            std::vector<std::uint32_t> idx;
            bool have_uv = false, have_idx = false;
            auto draco_it = gp.extensions.find("KHR_draco_mesh_compression");
            if (draco_it != gp.extensions.end()) {
                const tinygltf::Value& ext = draco_it->second;
                const tinygltf::Value& attrs = ext.Get("attributes");
                auto id_of = [&](const std::string& name) {
                    return attrs.IsObject() && attrs.Has(name) && attrs.Get(name).IsNumber()
                               ? attrs.Get(name).GetNumberAsInt()
                               : -1;
                };
                if (!ext.Has("bufferView") || !ext.Get("bufferView").IsNumber() || id_of("POSITION") < 0)
                    rd.fail(what + ": KHR_draco_mesh_compression without a bufferView and a POSITION");
                const int uv_id = textured ? id_of(uv_name) : -1;
                const auto bytes = rd.view_bytes(ext.Get("bufferView").GetNumberAsInt(), what);
                const DracoPrimitive d = decode_draco_primitive(bytes.first, bytes.second,
                                                                id_of("POSITION"), uv_id, path + ": " + what);
                for (const auto& q : d.positions) pos.insert(pos.end(), {q.x, q.y, q.z});
                for (const auto& q : d.texcoords) uv.insert(uv.end(), {q.x, q.y});
                have_uv = uv_id >= 0;
                idx = d.indices;
                have_idx = true;
                mode = TINYGLTF_MODE_TRIANGLES;
                if (!gp.targets.empty())
                    warn(what + ": morph targets of a Draco-compressed primitive are not applied");
            } else {
                auto pos_it = gp.attributes.find("POSITION");
                if (pos_it == gp.attributes.end()) rd.fail(what + " has no POSITION attribute");
                pos = rd.floats(pos_it->second, 3, what + " POSITION");
                auto uv_it = textured ? gp.attributes.find(uv_name) : gp.attributes.end();
                if (uv_it != gp.attributes.end()) {
                    uv = rd.floats(uv_it->second, 2, what + " " + uv_name);
                    have_uv = true;
                }
                if (gp.indices >= 0) {
                    idx = rd.indices(gp.indices, what + " indices");
                    have_idx = true;
                }
            }
            Primitive prim;
            prim.material = gp.material;
            if (gp.material >= static_cast<int>(model.materials.size()))
                rd.fail(what + ": material " + std::to_string(gp.material) + " does not exist");
            for (std::size_t t = 0; t < gp.targets.size() && draco_it == gp.extensions.end(); ++t) {
                const double w = t < weights.size() ? weights[t] : 0.0;
                auto d_it = gp.targets[t].find("POSITION");
                if (w == 0.0 || d_it == gp.targets[t].end()) continue;
                if (!std::isfinite(w)) rd.fail(what + ": morph weight " + std::to_string(t) + " is not finite");
                const auto d = rd.floats(d_it->second, 3, what + " morph target " + std::to_string(t));
                if (d.size() != pos.size())
                    rd.fail(what + ": morph target " + std::to_string(t) +
                            " and POSITION counts differ");
                for (std::size_t k = 0; k < pos.size(); ++k) pos[k] += float(w) * d[k];
            }
            prim.positions.resize(pos.size() / 3);
            for (std::size_t v = 0; v < prim.positions.size(); ++v)
                prim.positions[v] = glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
            if (textured) {
                if (!have_uv) {
                    warn(what + ": textured material without " + uv_name +
                         "; the texture is ignored there");
                } else {
                    if (uv.size() / 2 != prim.positions.size())
                        rd.fail(what + ": TEXCOORD and POSITION counts differ");
                    const Material& m = *textured;
                    const float c = std::cos(m.uv_rotation), sn = std::sin(m.uv_rotation);
                    prim.texcoords.resize(uv.size() / 2);
                    for (std::size_t v = 0; v < prim.texcoords.size(); ++v) {
                        const glm::vec2 q = m.uv_scale * glm::vec2(uv[2 * v], uv[2 * v + 1]);
                        prim.texcoords[v] =
                            m.uv_offset + glm::vec2(c * q.x + sn * q.y, -sn * q.x + c * q.y);
                    }
                }
            }
            if (!have_idx) {
                idx.resize(prim.positions.size());
                for (std::size_t v = 0; v < idx.size(); ++v) idx[v] = static_cast<std::uint32_t>(v);
            }
            for (auto v : idx)
                if (v >= prim.positions.size())
                    rd.fail(what + ": index " + std::to_string(v) + " is past the vertex count " +
                            std::to_string(prim.positions.size()));
            if (mode == TINYGLTF_MODE_TRIANGLES) {
                if (idx.size() % 3 != 0)
                    rd.fail(what + ": the index count is not a multiple of 3");
                prim.indices = std::move(idx);
            } else {
                for (std::size_t k = 2; k < idx.size(); ++k) {
                    std::uint32_t a, b, c;
                    if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
                        a = idx[0]; b = idx[k - 1]; c = idx[k];
                    } else if (k % 2 == 0) {
                        a = idx[k - 2]; b = idx[k - 1]; c = idx[k];
                    } else {
                        a = idx[k - 1]; b = idx[k - 2]; c = idx[k];
                    }
                    prim.indices.insert(prim.indices.end(), {a, b, c});
                }
            }
            mesh.primitives.push_back(std::move(prim));
        }
        return mesh;
    };
    for (std::size_t i = 0; i < model.meshes.size(); ++i)
        scene.meshes.push_back(build_mesh(i, model.meshes[i].weights));

    for (std::size_t i = 0; i < model.cameras.size(); ++i) {
        const auto& gc = model.cameras[i];
        Camera cam;
        cam.name = gc.name.empty() ? "camera" + std::to_string(i) : gc.name;
        if (gc.type == "perspective") {
            cam.yfov = static_cast<float>(gc.perspective.yfov);
            cam.aspect = static_cast<float>(gc.perspective.aspectRatio);
            cam.znear = static_cast<float>(gc.perspective.znear);
            cam.zfar = static_cast<float>(gc.perspective.zfar);
        } else if (gc.type == "orthographic") {
            cam.orthographic = true;
            cam.xmag = static_cast<float>(gc.orthographic.xmag);
            cam.ymag = static_cast<float>(gc.orthographic.ymag);
            cam.znear = static_cast<float>(gc.orthographic.znear);
            cam.zfar = static_cast<float>(gc.orthographic.zfar);
            if (!(std::fabs(cam.xmag) > 0.0f) || !(std::fabs(cam.ymag) > 0.0f) ||
                !std::isfinite(cam.xmag) || !std::isfinite(cam.ymag))
                rd.fail("camera '" + cam.name + "': orthographic xmag and ymag must be finite and "
                        "not zero");
            cam.xmag = std::fabs(cam.xmag);
            cam.ymag = std::fabs(cam.ymag);
        } else {
            rd.fail("camera '" + cam.name + "' has the unknown type '" + gc.type + "'");
        }
        scene.cameras.push_back(cam);
    }

    scene.nodes.resize(model.nodes.size());
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
        const auto& gn = model.nodes[i];
        Node& n = scene.nodes[i];
        n.name = gn.name.empty() ? "node" + std::to_string(i) : gn.name;
        std::string what = "node '" + n.name + "'";
        if (gn.mesh >= static_cast<int>(model.meshes.size()))
            rd.fail(what + ": mesh " + std::to_string(gn.mesh) + " does not exist");
        if (gn.camera >= static_cast<int>(model.cameras.size()))
            rd.fail(what + ": camera " + std::to_string(gn.camera) + " does not exist");
        n.mesh = gn.mesh;
        n.camera = gn.camera;
        // a node's own morph weights: its own copy of the mesh, blended at them
        if (gn.mesh >= 0 && !gn.weights.empty() &&
            gn.weights != model.meshes[std::size_t(gn.mesh)].weights) {
            n.mesh = int(scene.meshes.size());
            scene.meshes.push_back(build_mesh(std::size_t(gn.mesh), gn.weights));
        }
        if (gn.matrix.size() == 16) {
            glm::dmat4 m;
            for (int k = 0; k < 16; ++k) glm::value_ptr(m)[k] = gn.matrix[k];
            n.matrix = m;
        }
        if (gn.translation.size() == 3)
            n.translation = glm::dvec3(gn.translation[0], gn.translation[1], gn.translation[2]);
        if (gn.scale.size() == 3) n.scale = glm::dvec3(gn.scale[0], gn.scale[1], gn.scale[2]);
        if (gn.rotation.size() == 4)
            n.rotation = glm::normalize(
                glm::dquat(gn.rotation[3], gn.rotation[0], gn.rotation[1], gn.rotation[2]));
        auto finite = [](const std::vector<double>& v) {
            return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
        };
        if (!finite(gn.matrix) || !finite(gn.translation) || !finite(gn.scale) ||
            !finite(gn.rotation))
            rd.fail(what + ": its transform is not finite");
        for (int c : gn.children) {
            if (c < 0 || c >= static_cast<int>(model.nodes.size()))
                rd.fail(what + ": child " + std::to_string(c) + " does not exist");
            if (scene.nodes[static_cast<std::size_t>(c)].parent >= 0)
                rd.fail("node " + std::to_string(c) + " has two parents");
            scene.nodes[static_cast<std::size_t>(c)].parent = static_cast<int>(i);
            n.children.push_back(c);
        }
    }
    // a cycle would make some node its own ancestor
    for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
        int p = scene.nodes[i].parent;
        for (std::size_t steps = 0; p >= 0; ++steps) {
            if (steps > scene.nodes.size()) rd.fail("the node hierarchy has a cycle");
            p = scene.nodes[static_cast<std::size_t>(p)].parent;
        }
    }
    // The scene shown: the one chosen (an index or a name), else the file's default, else the
    // first; a file without scenes shows every root node. Nodes outside it are not in the scene.
    int sc = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (!scene_choice.empty()) {
        sc = -1;
        const bool number = scene_choice.find_first_not_of("0123456789") == std::string::npos &&
                            scene_choice.size() < 9;
        for (std::size_t k = 0; k < model.scenes.size(); ++k)
            if (model.scenes[k].name == scene_choice ||
                (number && std::stoi(scene_choice) == int(k)))
                sc = int(k);
        if (sc < 0) {
            std::string names;
            for (std::size_t k = 0; k < model.scenes.size(); ++k)
                names += (k ? ", " : "") + std::to_string(k) +
                         (model.scenes[k].name.empty() ? "" : " '" + model.scenes[k].name + "'");
            rd.fail("no scene '" + scene_choice + "' (" +
                    (names.empty() ? std::string("the file has none") : "it has " + names) + ")");
        }
    }
    if (sc < static_cast<int>(model.scenes.size())) {
        for (int r : model.scenes[static_cast<std::size_t>(sc)].nodes) {
            if (r < 0 || r >= static_cast<int>(model.nodes.size()))
                rd.fail("scene root " + std::to_string(r) + " does not exist");
            scene.roots.push_back(r);
        }
        std::vector<char> shown(scene.nodes.size(), 0);
        std::vector<int> stack(scene.roots.begin(), scene.roots.end());
        while (!stack.empty()) {
            const int n = stack.back();
            stack.pop_back();
            if (shown[std::size_t(n)]) continue;
            shown[std::size_t(n)] = 1;
            for (int c : scene.nodes[std::size_t(n)].children) stack.push_back(c);
        }
        for (std::size_t i = 0; i < scene.nodes.size(); ++i)
            if (!shown[i]) {
                scene.nodes[i].mesh = -1;
                scene.nodes[i].camera = -1;
            }
    } else {
        for (std::size_t i = 0; i < scene.nodes.size(); ++i)
            if (scene.nodes[i].parent < 0) scene.roots.push_back(static_cast<int>(i));
    }

    for (std::size_t a = 0; a < model.animations.size(); ++a) {
        const auto& ga = model.animations[a];
        for (std::size_t c = 0; c < ga.channels.size(); ++c) {
            const auto& gc = ga.channels[c];
            std::string what = "animation " + std::to_string(a) + " channel " + std::to_string(c);
            Channel ch;
            if (gc.target_path == "translation") ch.path = Path::Translation;
            else if (gc.target_path == "rotation") ch.path = Path::Rotation;
            else if (gc.target_path == "scale") ch.path = Path::Scale;
            else {
                warn(what + ": '" + gc.target_path + "' animation is not supported; ignored");
                continue;
            }
            if (gc.target_node < 0 || gc.target_node >= static_cast<int>(model.nodes.size()))
                rd.fail(what + ": target node " + std::to_string(gc.target_node) +
                        " does not exist");
            if (gc.sampler < 0 || gc.sampler >= static_cast<int>(ga.samplers.size()))
                rd.fail(what + ": sampler " + std::to_string(gc.sampler) + " does not exist");
            ch.node = gc.target_node;
            const auto& gs = ga.samplers[static_cast<std::size_t>(gc.sampler)];
            if (gs.interpolation == "STEP") ch.interpolation = Interpolation::Step;
            else if (gs.interpolation == "CUBICSPLINE") ch.interpolation = Interpolation::CubicSpline;
            else ch.interpolation = Interpolation::Linear;
            ch.times = rd.floats(gs.input, 1, what + " input");
            if (ch.times.empty()) rd.fail(what + ": a sampler without keyframes");
            for (std::size_t k = 1; k < ch.times.size(); ++k)
                if (ch.times[k] < ch.times[k - 1])
                    rd.fail(what + ": keyframe times are not increasing");
            int ncomp = ch.path == Path::Rotation ? 4 : 3;
            auto vals = rd.floats(gs.output, ncomp, what + " output");
            std::size_t per_key = ch.interpolation == Interpolation::CubicSpline ? 3 : 1;
            if (vals.size() != ch.times.size() * per_key * static_cast<std::size_t>(ncomp))
                rd.fail(what + ": output count does not match the keyframe count");
            for (std::size_t v = 0; v < vals.size() / static_cast<std::size_t>(ncomp); ++v) {
                const float* q = &vals[v * static_cast<std::size_t>(ncomp)];
                ch.values.push_back(glm::vec4(q[0], q[1], q[2], ncomp == 4 ? q[3] : 0.0f));
            }
            scene.channels.push_back(std::move(ch));
        }
    }
    if (!wrn.empty()) warn(wrn);
    scene.origin = far_origin(scene);
    return scene;
}

}  // namespace mflm
