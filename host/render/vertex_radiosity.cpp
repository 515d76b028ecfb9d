// vertex_radiosity.cpp — corners meet where their positions are bit-identical: the mesher computes
// each grid point once, so neighbouring patches of one surface share exact corners.
#include "render/vertex_radiosity.h"

#include <cmath>
#include <cstring>
#include <unordered_map>

namespace mflm {
namespace {

struct Key {
    std::int32_t node;
    float x, y, z;
    bool operator==(const Key& o) const {
        return node == o.node && x == o.x && y == o.y && z == o.z;
    }
};
struct KeyHash {
    std::size_t operator()(const Key& k) const {
        std::uint32_t b[4];
        std::memcpy(&b[0], &k.node, 4);
        std::memcpy(&b[1], &k.x, 4);
        std::memcpy(&b[2], &k.y, 4);
        std::memcpy(&b[3], &k.z, 4);
        std::size_t h = 1469598103934665603ull;
        for (auto v : b) h = (h ^ v) * 1099511628211ull;
        return h;
    }
};

}  // namespace

VertexRadiosity::VertexRadiosity(const Radani& r, float crease_degrees) {
    const std::size_t P = r.patches.size();
    std::vector<std::int32_t> node_of(P, -1);
    for (const auto& m : r.meshes)
        for (std::uint32_t p = m.first; p < m.first + m.count; ++p) node_of[p] = m.node;
    std::unordered_map<Key, std::vector<std::uint32_t>, KeyHash> at;
    at.reserve(P * 2);
    for (std::uint32_t p = 0; p < P; ++p)
        for (std::uint32_t c = 0; c < r.patches[p].n_corners; ++c) {
            const glm::vec3& v = r.patches[p].corners[c];
            at[Key{node_of[p], v.x, v.y, v.z}].push_back(p);
        }
    const float cos_crease = std::cos(crease_degrees * 3.14159265f / 180.0f);
    offsets_.assign(4 * P + 1, 0);
    for (std::uint32_t p = 0; p < P; ++p) {
        const RadaniPatch& pp = r.patches[p];
        for (std::uint32_t c = 0; c < 4; ++c) {
            const std::size_t i = 4 * std::size_t(p) + c;
            if (c < pp.n_corners) {
                const glm::vec3& v = pp.corners[c];
                const auto& around = at[Key{node_of[p], v.x, v.y, v.z}];
                float total = 0.0f;
                const std::size_t begin = neighbours_.size();
                for (std::uint32_t q : around) {
                    const RadaniPatch& qq = r.patches[q];
                    if (q != p && (glm::dot(qq.normal, pp.normal) < cos_crease ||
                                   qq.reflectance != pp.reflectance || qq.emission != pp.emission))
                        continue;
                    neighbours_.push_back(q);
                    weights_.push_back(qq.area);
                    total += qq.area;
                }
                for (std::size_t k = begin; k < weights_.size(); ++k)
                    weights_[k] = total > 0.0f ? weights_[k] / total : 1.0f / float(weights_.size() - begin);
            }
            offsets_[i + 1] = static_cast<std::uint32_t>(neighbours_.size());
        }
    }
}

void VertexRadiosity::evaluate(const Radani& r, int f, std::vector<glm::vec3>& out) const {
    const std::size_t P = r.patches.size();
    out.assign(4 * P, glm::vec3(0.0f));
    const float* b = r.radiosity.data() + std::size_t(f) * P * 3;
    for (std::size_t i = 0; i < 4 * P; ++i) {
        glm::vec3 s(0.0f);
        for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
            const float* q = b + std::size_t(neighbours_[k]) * 3;
            s += weights_[k] * glm::vec3(q[0], q[1], q[2]);
        }
        out[i] = s;
    }
}

}  // namespace mflm
