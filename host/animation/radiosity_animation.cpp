// radiosity_animation.cpp — corners of one mesh node at the same position share a vertex.
#include "animation/radiosity_animation.h"

#include <cstring>
#include <unordered_map>

namespace mflm {

void index_patch_vertices(RadiosityAnimation& r) {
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
            std::uint64_t h = 1469598103934665603ull;
            for (auto v : b) h = (h ^ v) * 1099511628211ull;
            return static_cast<std::size_t>(h);
        }
    };
    const std::size_t P = r.patches.size();
    std::vector<std::int32_t> node_of(P, -1);
    for (const auto& m : r.meshes)
        for (std::uint32_t p = m.first; p < m.first + m.count && p < P; ++p) node_of[p] = m.node;
    std::unordered_map<Key, std::uint32_t, KeyHash> index;
    index.reserve(2 * P);
    r.vertices.clear();
    r.corner_vertex.assign(4 * P, kNoVertex);
    for (std::size_t p = 0; p < P; ++p)
        for (std::uint32_t c = 0; c < r.patches[p].n_corners && c < 4; ++c) {
            const glm::vec3& v = r.patches[p].corners[c];
            auto [it, fresh] = index.emplace(Key{node_of[p], v.x, v.y, v.z},
                                             static_cast<std::uint32_t>(r.vertices.size()));
            if (fresh) r.vertices.push_back(v);
            r.corner_vertex[4 * p + c] = it->second;
        }
}

}  // namespace mflm
