// baked_gltf.cpp — a node, mesh and primitive per baked mesh (POSITION with its bounds,
// COLOR_0, 16- or 32-bit indices), one unlit white material, a node per camera at the frame.
#include "io/baked_gltf.h"

#include <cfloat>
#include <string>

#include <glm/gtc/type_ptr.hpp>

#include "io/glb_writer.h"
#include "render/camera.h"

namespace mflm {
namespace {

using nlohmann::json;

bool is_identity(const std::array<float, 16>& m) {
    for (int i = 0; i < 16; ++i)
        if (m[std::size_t(i)] != (i % 5 == 0 ? 1.0f : 0.0f)) return false;
    return true;
}

json camera_of(const AnimationCamera& c, float depth) {
    if (c.orthographic) {
        const float znear = c.znear > 0.0f ? c.znear : 0.0f;
        const float zfar = c.zfar > znear ? c.zfar : znear + depth;
        return {{"name", c.camera_name}, {"type", "orthographic"},
                {"orthographic", {{"xmag", c.xmag}, {"ymag", c.ymag}, {"znear", znear}, {"zfar", zfar}}}};
    }
    json p = {{"yfov", c.yfov > 0.0f ? c.yfov : 0.8f}, {"znear", c.znear > 0.0f ? c.znear : 0.01f}};
    if (c.aspect > 0.0f) p["aspectRatio"] = c.aspect;
    if (c.zfar > 0.0f) p["zfar"] = c.zfar;
    return {{"name", c.camera_name}, {"type", "perspective"}, {"perspective", p}};
}

void add_mesh(GlbWriter& glb, const BakedScene& s, std::size_t mi, int f, const std::vector<glm::vec3>& colour,
              const std::vector<glm::vec3>* radiance, const std::string& name, json& nodes) {
    const BakedMesh& m = s.meshes()[mi];
    if (m.corner.empty() || m.indices.empty()) return;
    std::vector<glm::vec3> pos;
    s.positions(mi, f, pos);
    glm::vec3 lo(FLT_MAX), hi(-FLT_MAX);
    for (const glm::vec3& q : pos) {
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    const int position = glb.add_accessor(pos.data(), pos.size(), GlbWriter::kFloat, "VEC3", GlbWriter::kArrayBuffer,
                                          json{lo.x, lo.y, lo.z}, json{hi.x, hi.y, hi.z});
    const int color = glb.add_accessor(colour.data() + m.first_vertex, m.corner.size(), GlbWriter::kFloat, "VEC3",
                                       GlbWriter::kArrayBuffer);
    json attributes = {{"POSITION", position}, {"COLOR_0", color}};
    if (radiance)
        attributes["_RADIANCE"] = glb.add_accessor(radiance->data() + m.first_vertex, m.corner.size(), GlbWriter::kFloat,
                                                   "VEC3", GlbWriter::kArrayBuffer);
    int indices;
    if (m.corner.size() <= 0xffff) {
        const std::vector<std::uint16_t> small(m.indices.begin(), m.indices.end());
        indices = glb.add_accessor(small.data(), small.size(), GlbWriter::kUnsignedShort, "SCALAR",
                                   GlbWriter::kElementArrayBuffer);
    } else {
        indices = glb.add_accessor(m.indices.data(), m.indices.size(), GlbWriter::kUnsignedInt, "SCALAR",
                                   GlbWriter::kElementArrayBuffer);
    }
    json& meshes = glb.doc()["meshes"];
    meshes.push_back({{"name", name},
                      {"primitives", {{{"attributes", attributes},
                                       {"indices", indices}, {"material", 0}}}}});
    json node = {{"name", name}, {"mesh", meshes.size() - 1}};
    const std::array<float, 16> matrix = s.node_matrix(mi, f);
    if (!is_identity(matrix)) node["matrix"] = matrix;
    nodes.push_back(node);
}

}  // namespace

std::vector<unsigned char> baked_frame_glb(const RadiosityAnimation& r, const BakedScene& s, int f,
                                           const std::vector<glm::vec3>& colour, BakedFrameNames names,
                                           const std::vector<glm::vec3>* radiance) {
    GlbWriter glb;
    json& doc = glb.doc();
    doc["asset"]["generator"] = "mflm " + r.mflm_version;
    doc["asset"]["extras"] = {{"scene", r.scene_name}, {"frame", r.first_frame + f}, {"fps", r.fps}};
    glb.use_extension("KHR_materials_unlit");
    doc["materials"] = {{{"name", "baked radiance"},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 1}}},
                         {"extensions", {{"KHR_materials_unlit", json::object()}}}}};
    doc["meshes"] = json::array();
    json nodes = json::array();
    for (std::size_t mi = 0; mi < s.meshes().size(); ++mi)
        add_mesh(glb, s, mi, f, colour, radiance, names.by_index ? "mflm_mesh_" + std::to_string(mi) : s.meshes()[mi].name,
                 nodes);
    float depth = 0.0f;  // the far plane of an orthographic camera without one: past the scene
    for (const AnimationCamera& c : r.cameras)
        if (c.orthographic && !(c.zfar > c.znear) && depth == 0.0f) {
            glm::vec3 lo, hi;
            s.bounds(lo, hi);
            depth = 2.0f * glm::length(hi - lo) + 1.0f;
        }
    if (!r.cameras.empty()) doc["cameras"] = json::array();
    for (std::size_t c = 0; c < r.cameras.size(); ++c) {
        doc["cameras"].push_back(camera_of(r.cameras[c], depth));
        const glm::mat4 to_world = glm::inverse(frame_camera(r, int(c), f).view);
        const float* m = glm::value_ptr(to_world);
        nodes.push_back({{"name", r.cameras[c].name}, {"camera", c}, {"matrix", std::vector<float>(m, m + 16)}});
    }
    json roots = json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i) roots.push_back(i);
    doc["nodes"] = nodes;
    doc["scenes"] = {{{"nodes", roots}}};
    doc["scene"] = 0;
    if (doc["meshes"].empty()) doc.erase("meshes");
    return glb.bytes();
}

}  // namespace mflm
