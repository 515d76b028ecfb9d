// baked_scene.cpp — vertices of a mesh node merged where the .radani's shared vertex and the
// corner's average agree (VertexRadiosity::same_average); placed and coloured by frame.
#include "render/baked_scene.h"

#include <cfloat>
#include <cmath>
#include <unordered_map>

namespace mflm {
namespace {

// Whether a 3x4 row-major matrix is a translation, rotation and scale (glTF's node matrices
// must be): its columns orthogonal. A shear is not.
bool is_trs(const float* m) {
    glm::vec3 col[3];
    for (int c = 0; c < 3; ++c) col[c] = glm::vec3(m[c], m[4 + c], m[8 + c]);
    for (int a = 0; a < 3; ++a) {
        const float la = glm::length(col[a]);
        if (!(la > 0.0f) || !std::isfinite(la)) return false;
        for (int b = a + 1; b < 3; ++b)
            if (std::fabs(glm::dot(col[a], col[b])) > 1e-4f * la * glm::length(col[b])) return false;
    }
    return true;
}

}  // namespace

BakedScene::BakedScene(const RadiosityAnimation& r) : r_(r), vertex_(r) {
    // corners at one place in the rest pose that a deformation parts (a seam, lips) stay apart
    auto together_always = [&](std::size_t a, std::size_t b) {
        const std::int32_t ra = r.deformed_row.empty() ? -1 : r.deformed_row[a / 4];
        const std::int32_t rb = r.deformed_row.empty() ? -1 : r.deformed_row[b / 4];
        if (ra < 0 && rb < 0) return true;
        if (ra < 0 || rb < 0) return false;
        for (int sol = 0; sol < r.solution_count(); ++sol) {
            const std::size_t base = std::size_t(sol) * r.deformed_rows();
            if (r.deformed_corners[(base + std::size_t(ra)) * 3 + a % 4] !=
                r.deformed_corners[(base + std::size_t(rb)) * 3 + b % 4])
                return false;
        }
        return true;
    };
    for (std::size_t mi = 0; mi < r.meshes.size(); ++mi) {
        const AnimationMesh& am = r.meshes[mi];
        BakedMesh m;
        m.name = am.name.empty() ? "mesh" + std::to_string(mi) : am.name;
        m.group = am.group;
        m.first_vertex = static_cast<std::uint32_t>(vertices_);
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> alike;  // (vertex, average) -> vertices
        auto vertex_of = [&](std::size_t corner) {
            const std::uint32_t v = r.corner_vertex.empty() ? kNoVertex : r.corner_vertex[corner];
            if (v != kNoVertex) {
                std::vector<std::uint32_t>& same = alike[std::uint64_t(v) * 0x9E3779B97F4A7C15ull ^ vertex_.average_hash(corner)];
                for (std::uint32_t k : same)
                    if (r.corner_vertex[m.corner[k]] == v && vertex_.same_average(m.corner[k], corner) &&
                        together_always(m.corner[k], corner))
                        return k;
                same.push_back(std::uint32_t(m.corner.size()));
            }
            m.corner.push_back(std::uint32_t(corner));
            return std::uint32_t(m.corner.size() - 1);
        };
        for (std::uint32_t p = am.first; p < am.first + am.count && p < r.patches.size(); ++p) {
            const AnimationPatch& pp = r.patches[p];
            if (!r.deformed_row.empty() && r.deformed_row[p] >= 0) m.deforming = true;
            std::uint32_t v[4] = {0, 0, 0, 0};
            for (std::uint32_t c = 0; c < pp.n_corners; ++c) v[c] = vertex_of(4 * std::size_t(p) + c);
            auto triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
                if (a == b || b == c || a == c) return;  // no area
                m.indices.insert(m.indices.end(), {a, b, c});
            };
            triangle(v[0], v[1], v[2]);
            if (pp.n_corners == 4) triangle(v[0], v[2], v[3]);
        }
        if (m.group >= 0)
            for (int f = 0; f < r.frame_count() && !m.world_positions; ++f)
                m.world_positions = !is_trs(&r.group_forward[std::size_t(m.group)][std::size_t(f) * 12]);
        vertices_ += m.corner.size();
        meshes_.push_back(std::move(m));
    }
}

std::size_t BakedScene::triangle_count() const {
    std::size_t n = 0;
    for (const BakedMesh& m : meshes_) n += m.indices.size() / 3;
    return n;
}

void BakedScene::positions(std::size_t mi, int f, std::vector<glm::vec3>& out) const {
    const BakedMesh& m = meshes_[mi];
    out.resize(m.corner.size());
    for (std::size_t k = 0; k < m.corner.size(); ++k) {
        const std::size_t p = m.corner[k] / 4;
        const std::uint32_t c = m.corner[k] % 4;
        out[k] = m.world_positions ? r_.world_corner(p, f, c) : r_.local_corner(p, f, c);
    }
}

void BakedScene::radiance(int f, std::vector<glm::vec3>& out) const {
    std::vector<glm::vec3> corners;
    vertex_.evaluate(r_, f, corners);
    out.resize(vertices_);
    for (const BakedMesh& m : meshes_)
        for (std::size_t k = 0; k < m.corner.size(); ++k)
            out[m.first_vertex + k] = corners[m.corner[k]] * (1.0f / 3.14159265f);
}

std::array<float, 16> BakedScene::node_matrix(std::size_t mi, int f) const {
    const BakedMesh& m = meshes_[mi];
    std::array<float, 16> out{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    if (m.group < 0 || m.world_positions) return out;
    const float* rows = &r_.group_forward[std::size_t(m.group)][std::size_t(f) * 12];
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 4; ++col) out[std::size_t(col * 4 + row)] = rows[row * 4 + col];
    return out;
}

void BakedScene::bounds(glm::vec3& lo, glm::vec3& hi) const {
    std::call_once(bounds_once_, [&] {
        lo_ = glm::vec3(FLT_MAX);
        hi_ = glm::vec3(-FLT_MAX);
        for (const BakedMesh& m : meshes_)
            for (int f = 0; f < (m.group < 0 && !m.deforming ? 1 : r_.frame_count()); ++f)
                for (std::uint32_t corner : m.corner) {
                    const glm::vec3 q = r_.world_corner(corner / 4, f, corner % 4);
                    lo_ = glm::min(lo_, q);
                    hi_ = glm::max(hi_, q);
                }
    });
    lo = lo_;
    hi = hi_;
}

}  // namespace mflm
