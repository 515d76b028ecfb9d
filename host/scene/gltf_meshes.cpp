// gltf_meshes.cpp — glTF meshes into the scene's triangles: each primitive's vertices from its
// accessors or its Draco stream, morph targets blended (and kept), skinning weights.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "scene/draco_primitive.h"
#include "scene/gltf_parts.h"
#include "util/error.h"

namespace mflm {
namespace {

// Where a primitive's vertices come from: a KHR_draco_mesh_compression stream, or its accessors.
// uv_name: the TEXCOORD set the material's texture reads ("" when untextured).
struct PrimitiveSource {
    std::vector<float> pos, uv;
    std::vector<std::uint32_t> idx;
    bool have_uv = false, have_idx = false, draco = false;
};

PrimitiveSource read_primitive_source(const tinygltf::Primitive& gp, const GltfReader& rd,
                                      const std::string& uv_name, const std::string& where,
                                      const std::string& what) {
    PrimitiveSource out;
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
        const int uv_id = uv_name.empty() ? -1 : id_of(uv_name);
        const auto bytes = rd.view_bytes(ext.Get("bufferView").GetNumberAsInt(), what);
        const DracoPrimitive d =
            decode_draco_primitive(bytes.first, bytes.second, id_of("POSITION"), uv_id, where);
        for (const auto& q : d.positions) out.pos.insert(out.pos.end(), {q.x, q.y, q.z});
        for (const auto& q : d.texcoords) out.uv.insert(out.uv.end(), {q.x, q.y});
        out.have_uv = uv_id >= 0;
        out.idx = d.indices;
        out.have_idx = true;
        out.draco = true;
        return out;
    }
    auto pos_it = gp.attributes.find("POSITION");
    if (pos_it == gp.attributes.end()) rd.fail(what + " has no POSITION attribute");
    out.pos = rd.floats(pos_it->second, 3, what + " POSITION");
    auto uv_it = uv_name.empty() ? gp.attributes.end() : gp.attributes.find(uv_name);
    if (uv_it != gp.attributes.end()) {
        out.uv = rd.floats(uv_it->second, 2, what + " " + uv_name);
        out.have_uv = true;
    }
    if (gp.indices >= 0) {
        out.idx = rd.indices(gp.indices, what + " indices");
        out.have_idx = true;
    }
    return out;
}

// JOINTS_n / WEIGHTS_n, every set the primitive has, four influences each.
void read_skinning(const tinygltf::Primitive& gp, const GltfReader& rd, Primitive& prim, const std::string& what) {
    std::vector<std::vector<float>> joints, weights;
    for (int set = 0;; ++set) {
        const auto j = gp.attributes.find("JOINTS_" + std::to_string(set));
        const auto w = gp.attributes.find("WEIGHTS_" + std::to_string(set));
        if (j == gp.attributes.end() || w == gp.attributes.end()) break;
        joints.push_back(rd.floats(j->second, 4, what + " JOINTS_" + std::to_string(set)));
        weights.push_back(rd.floats(w->second, 4, what + " WEIGHTS_" + std::to_string(set)));
        if (joints.back().size() != 4 * prim.positions.size() || weights.back().size() != joints.back().size())
            rd.fail(what + ": JOINTS_" + std::to_string(set) + ", WEIGHTS_" + std::to_string(set) +
                    " and POSITION counts differ");
    }
    if (joints.empty()) return;
    const std::size_t sets = joints.size(), m = 4 * sets;
    prim.influences = int(m);
    prim.joints.resize(prim.positions.size() * m);
    prim.weights.resize(prim.joints.size());
    for (std::size_t v = 0; v < prim.positions.size(); ++v)
        for (std::size_t s = 0; s < sets; ++s)
            for (std::size_t i = 0; i < 4; ++i) {
                const float jv = joints[s][4 * v + i], wv = weights[s][4 * v + i];
                if (!(jv >= 0.0f && jv < 65536.0f) || jv != std::floor(jv))
                    rd.fail(what + ": JOINTS_" + std::to_string(s) + " holds " + std::to_string(jv) + ", not a joint index");
                if (!(wv >= 0.0f))
                    rd.fail(what + ": WEIGHTS_" + std::to_string(s) + " holds a negative weight");
                prim.joints[v * m + 4 * s + i] = std::uint32_t(jv);
                prim.weights[v * m + 4 * s + i] = wv;
            }
}

}  // namespace

// A mesh with its morph targets blended at `weights` (the mesh's default weights, or a
// node's own): POSITION plus the weighted targets' displacements.
Mesh build_mesh(const tinygltf::Model& model, const GltfReader& rd, const Scene& scene,
            const Warn& warn, std::size_t i, const std::vector<double>& weights) {
    const auto& gmesh = model.meshes[i];
    Mesh mesh;
    mesh.name = gmesh.name.empty() ? "mesh" + std::to_string(i) : gmesh.name;
    for (double w : weights) mesh.weights.push_back(float(w));
    // (glTF: every primitive has as many morph targets, and weights name one each)
    for (const auto& gp : gmesh.primitives)
        if (gp.targets.size() != gmesh.primitives[0].targets.size())
            rd.fail("mesh '" + mesh.name + "': its primitives have different morph target counts");
    if (!weights.empty() && !gmesh.primitives.empty() && weights.size() != gmesh.primitives[0].targets.size())
        rd.fail("mesh '" + mesh.name + "': " + std::to_string(weights.size()) + " morph weights for " +
                std::to_string(gmesh.primitives[0].targets.size()) + " targets");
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
        const PrimitiveSource src = read_primitive_source(gp, rd, textured ? uv_name : "",
                                                          scene.path + ": " + what, what);
        if (src.draco) {
            mode = TINYGLTF_MODE_TRIANGLES;
            if (!gp.targets.empty())
                warn(what + ": morph targets of a Draco-compressed primitive are not applied");
            if (gp.attributes.count("JOINTS_0"))
                warn(what + ": the skin of a Draco-compressed primitive is not applied (it keeps its bind pose)");
        }
        std::vector<float> pos = src.pos;
        const std::vector<float>& uv = src.uv;
        std::vector<std::uint32_t> idx = src.idx;
        const bool have_uv = src.have_uv, have_idx = src.have_idx;
        Primitive prim;
        prim.material = gp.material;
        if (gp.material >= static_cast<int>(model.materials.size()))
            rd.fail(what + ": material " + std::to_string(gp.material) + " does not exist");
        for (std::size_t t = 0; t < gp.targets.size() && !src.draco; ++t) {
            const double w = t < weights.size() ? weights[t] : 0.0;
            if (!std::isfinite(w)) rd.fail(what + ": morph weight " + std::to_string(t) + " is not finite");
            auto d_it = gp.targets[t].find("POSITION");
            std::vector<float> d;
            if (d_it != gp.targets[t].end()) {
                d = rd.floats(d_it->second, 3, what + " morph target " + std::to_string(t));
                if (d.size() != pos.size())
                    rd.fail(what + ": morph target " + std::to_string(t) + " and POSITION counts differ");
            }
            // every target kept (an animation of the weights poses the mesh frame by frame)
            prim.morph_targets.emplace_back(pos.size() / 3, glm::vec3(0.0f));
            for (std::size_t v = 0; v < d.size() / 3; ++v)
                prim.morph_targets.back()[v] = glm::vec3(d[3 * v], d[3 * v + 1], d[3 * v + 2]);
            if (w != 0.0)
                for (std::size_t k = 0; k < d.size(); ++k) pos[k] += float(w) * d[k];
        }
        prim.positions.resize(pos.size() / 3);
        for (std::size_t v = 0; v < prim.positions.size(); ++v)
            prim.positions[v] = glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
        if (!src.draco) read_skinning(gp, rd, prim, what);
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
}

}  // namespace mflm
