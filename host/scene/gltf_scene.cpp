// gltf_scene.cpp — tinygltf → Scene: node hierarchy, meshes, materials, animation, cameras, with
// every accessor checked before it is read.
#include "scene/gltf_scene.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "io/binary_file.h"
#include "util/error.h"

namespace mflm {
namespace {

class Reader {
public:
    Reader(const tinygltf::Model& m, const std::string& path) : m_(m), path_(path) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(path_ + ": " + what);
    }

    // Reads accessor `index` as `ncomp` floats per element (float, or normalized integers).
    std::vector<float> floats(int index, int ncomp, const std::string& what) const {
        const auto& acc = accessor(index, what);
        if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != ncomp)
            fail(what + ": accessor " + std::to_string(index) + " has the wrong element type");
        const unsigned char* base;
        std::size_t stride;
        locate(acc, index, what, &base, &stride);  // before sizing anything by its count
        std::vector<float> out(acc.count * static_cast<std::size_t>(ncomp));
        for (std::size_t e = 0; e < acc.count; ++e) {
            const unsigned char* p = base + e * stride;
            for (int c = 0; c < ncomp; ++c) {
                float v;
                switch (acc.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p + 4 * c, 4); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = p[c] / 255.0f; break;
                    case TINYGLTF_COMPONENT_TYPE_BYTE:
                        v = std::max(static_cast<signed char>(p[c]) / 127.0f, -1.0f); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                        std::uint16_t u; std::memcpy(&u, p + 2 * c, 2); v = u / 65535.0f; break;
                    }
                    case TINYGLTF_COMPONENT_TYPE_SHORT: {
                        std::int16_t s; std::memcpy(&s, p + 2 * c, 2);
                        v = std::max(s / 32767.0f, -1.0f); break;
                    }
                    default: fail(what + ": accessor " + std::to_string(index) +
                                  " has an unsupported component type");
                }
                if (!std::isfinite(v))
                    fail(what + ": accessor " + std::to_string(index) +
                         " holds a NaN or infinite value");
                out[e * static_cast<std::size_t>(ncomp) + static_cast<std::size_t>(c)] = v;
            }
        }
        return out;
    }

    std::vector<std::uint32_t> indices(int index, const std::string& what) const {
        const auto& acc = accessor(index, what);
        if (acc.type != TINYGLTF_TYPE_SCALAR)
            fail(what + ": index accessor " + std::to_string(index) + " is not scalar");
        const unsigned char* base;
        std::size_t stride;
        locate(acc, index, what, &base, &stride);
        std::vector<std::uint32_t> out(acc.count);
        for (std::size_t e = 0; e < acc.count; ++e) {
            const unsigned char* p = base + e * stride;
            switch (acc.componentType) {
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: out[e] = p[0]; break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                    std::uint16_t u; std::memcpy(&u, p, 2); out[e] = u; break;
                }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&out[e], p, 4); break;
                default: fail(what + ": index accessor " + std::to_string(index) +
                              " has a component type indices cannot have");
            }
        }
        return out;
    }

private:
    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size())
            fail(what + ": accessor " + std::to_string(index) + " does not exist");
        const auto& acc = m_.accessors[static_cast<std::size_t>(index)];
        if (acc.sparse.isSparse)
            fail(what + ": accessor " + std::to_string(index) + " is sparse (not supported)");
        if (acc.bufferView < 0)
            fail(what + ": accessor " + std::to_string(index) + " has no buffer view");
        return acc;
    }

    void locate(const tinygltf::Accessor& acc, int index, const std::string& what,
                const unsigned char** base, std::size_t* stride) const {
        if (static_cast<std::size_t>(acc.bufferView) >= m_.bufferViews.size())
            fail(what + ": accessor " + std::to_string(index) + " names a missing buffer view");
        const auto& view = m_.bufferViews[static_cast<std::size_t>(acc.bufferView)];
        if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= m_.buffers.size())
            fail(what + ": buffer view " + std::to_string(acc.bufferView) +
                 " names a missing buffer");
        const auto& buf = m_.buffers[static_cast<std::size_t>(view.buffer)];
        int s = acc.ByteStride(view);
        if (s <= 0) fail(what + ": accessor " + std::to_string(index) + " has a bad stride");
        std::size_t elem = static_cast<std::size_t>(
            tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(acc.componentType)) *
            tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)));
        // every sum checked against overflow: counts and offsets come from the file
        const std::size_t len = view.byteLength, step = static_cast<std::size_t>(s);
        const bool fits =
            len <= buf.data.size() && view.byteOffset <= buf.data.size() - len &&
            (acc.count == 0 ||
             (acc.byteOffset <= len && elem <= len - acc.byteOffset &&
              acc.count - 1 <= (len - acc.byteOffset - elem) / step));
        if (!fits)
            fail(what + ": accessor " + std::to_string(index) +
                 " reads past the end of its buffer");
        *base = buf.data.data() + view.byteOffset + acc.byteOffset;
        *stride = static_cast<std::size_t>(s);
    }

    const tinygltf::Model& m_;
    std::string path_;
};

glm::vec3 vec3_or(const std::vector<double>& v, glm::vec3 def) {
    return v.size() >= 3 ? glm::vec3(float(v[0]), float(v[1]), float(v[2])) : def;
}

}  // namespace

Scene load_gltf_scene(const std::string& path, std::vector<std::string>* warnings) {
    if (!std::filesystem::is_regular_file(path))
        throw InputError(path + ": no such scene file");
    std::string ext = std::filesystem::path(path).extension().string();
    for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".glb" && ext != ".gltf")
        throw InputError(path + ": not a glTF file (expected .gltf or .glb)");
    return load_gltf_scene_from_memory(read_whole_file(path, "scene file"), path, ext == ".glb",
                                       warnings);
}

Scene load_gltf_scene_from_memory(const std::vector<unsigned char>& bytes, const std::string& path,
                                  bool binary, std::vector<std::string>* warnings) {
    auto warn = [&](const std::string& w) {
        if (warnings) warnings->push_back(path + ": " + w);
    };
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, wrn;
    const std::string base_dir = std::filesystem::path(path).parent_path().string();
    if (bytes.size() > 0xffffffffu) throw InputError(path + ": the scene file is over 4 GiB");
    const auto size = static_cast<unsigned int>(bytes.size());
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &wrn, bytes.data(), size, base_dir)
               : loader.LoadASCIIFromString(&model, &err, &wrn,
                                            reinterpret_cast<const char*>(bytes.data()), size,
                                            base_dir);
    if (!ok) {
        if (err.empty()) err = "could not be parsed";
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        for (auto& ch : err) if (ch == '\n') ch = ';';
        throw InputError(path + ": invalid glTF: " + err);
    }
    Reader rd(model, path);

    Scene scene;
    scene.path = path;
    scene.name = std::filesystem::path(path).stem().string();
    scene.content_hash = fnv1a(bytes.data(), bytes.size());

    for (std::size_t i = 0; i < model.materials.size(); ++i) {
        const auto& gm = model.materials[i];
        Material mat;
        mat.name = gm.name.empty() ? "material" + std::to_string(i) : gm.name;
        mat.reflectance = vec3_or(gm.pbrMetallicRoughness.baseColorFactor, glm::vec3(1.0f));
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
        mat.double_sided = gm.doubleSided;
        const auto& tex = gm.pbrMetallicRoughness.baseColorTexture;
        if (tex.index >= 0) {
            if (tex.index >= int(model.textures.size()))
                rd.fail("material '" + mat.name + "': texture " + std::to_string(tex.index) +
                        " does not exist");
            mat.base_color_texture = tex.index;
            mat.base_color_texcoord = tex.texCoord;
            if (tex.extensions.count("KHR_texture_transform"))
                warn("material '" + mat.name + "': KHR_texture_transform is ignored");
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

    for (std::size_t i = 0; i < model.meshes.size(); ++i) {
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
            auto pos_it = gp.attributes.find("POSITION");
            if (pos_it == gp.attributes.end()) rd.fail(what + " has no POSITION attribute");
            auto pos = rd.floats(pos_it->second, 3, what + " POSITION");
            Primitive prim;
            prim.material = gp.material;
            if (gp.material >= static_cast<int>(model.materials.size()))
                rd.fail(what + ": material " + std::to_string(gp.material) + " does not exist");
            prim.positions.resize(pos.size() / 3);
            for (std::size_t v = 0; v < prim.positions.size(); ++v)
                prim.positions[v] = glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
            if (gp.material >= 0 && scene.materials[std::size_t(gp.material)].base_color_texture >= 0) {
                const int set = scene.materials[std::size_t(gp.material)].base_color_texcoord;
                auto uv_it = gp.attributes.find("TEXCOORD_" + std::to_string(set));
                if (uv_it == gp.attributes.end()) {
                    warn(what + ": textured material without TEXCOORD_" + std::to_string(set) +
                         "; the texture is ignored there");
                } else {
                    auto uv = rd.floats(uv_it->second, 2, what + " TEXCOORD_" + std::to_string(set));
                    if (uv.size() / 2 != prim.positions.size())
                        rd.fail(what + ": TEXCOORD and POSITION counts differ");
                    prim.texcoords.resize(uv.size() / 2);
                    for (std::size_t v = 0; v < prim.texcoords.size(); ++v)
                        prim.texcoords[v] = glm::vec2(uv[2 * v], uv[2 * v + 1]);
                }
            }
            std::vector<std::uint32_t> idx;
            if (gp.indices >= 0) {
                idx = rd.indices(gp.indices, what + " indices");
            } else {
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
        scene.meshes.push_back(std::move(mesh));
    }

    for (std::size_t i = 0; i < model.cameras.size(); ++i) {
        const auto& gc = model.cameras[i];
        PerspectiveCamera cam;
        cam.name = gc.name.empty() ? "camera" + std::to_string(i) : gc.name;
        if (gc.type == "perspective") {
            cam.yfov = static_cast<float>(gc.perspective.yfov);
            cam.aspect = static_cast<float>(gc.perspective.aspectRatio);
            cam.znear = static_cast<float>(gc.perspective.znear);
            cam.zfar = static_cast<float>(gc.perspective.zfar);
        } else {
            warn("camera '" + cam.name + "' is not perspective; treated as perspective");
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
        if (gn.matrix.size() == 16) {
            glm::mat4 m;
            for (int k = 0; k < 16; ++k) glm::value_ptr(m)[k] = static_cast<float>(gn.matrix[k]);
            n.matrix = m;
        }
        if (gn.translation.size() == 3) n.translation = vec3_or(gn.translation, glm::vec3(0.0f));
        if (gn.scale.size() == 3) n.scale = vec3_or(gn.scale, glm::vec3(1.0f));
        if (gn.rotation.size() == 4)
            n.rotation = glm::normalize(glm::quat(float(gn.rotation[3]), float(gn.rotation[0]),
                                                  float(gn.rotation[1]), float(gn.rotation[2])));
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
    int sc = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (sc < static_cast<int>(model.scenes.size())) {
        for (int r : model.scenes[static_cast<std::size_t>(sc)].nodes) {
            if (r < 0 || r >= static_cast<int>(model.nodes.size()))
                rd.fail("scene root " + std::to_string(r) + " does not exist");
            scene.roots.push_back(r);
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
    return scene;
}

}  // namespace mflm
