// vertex_radiosity.cpp — corners share a vertex where the .radani says so (index_patch_vertices);
// a corner averages the patches around its vertex that lie on its smooth surface and are covered
// alike.
#include "render/vertex_radiosity.h"

#include <cmath>
#include <cstring>

namespace mflm {

namespace {

// Whether corner values of patch p take patch q's radiosity, by how near surfaces cover them
// (RadiosityAnimation::cover): open patches average the open ones only, so the light caught under a lamp
// just below a ceiling does not darken the ceiling beside it; a patch covered in part shows the
// open ones around it (its own value mixes both, and its open part is what is seen); a covered
// one, hidden anyway, the covered ones.
bool shares_light(std::uint8_t cp, std::uint8_t cq) {
    constexpr std::uint8_t kOpen = 0, kCovered = 1;
    if (cp == kCovered) return cq == kCovered;
    return cq == kOpen;
}

}  // namespace

VertexRadiosity::VertexRadiosity(const RadiosityAnimation& r, float crease_degrees) {
    const std::size_t P = r.patches.size();
    auto cover = [&](std::uint32_t p) { return r.cover.empty() ? std::uint8_t(0) : r.cover[p]; };
    // the patches around every vertex, in CSR form
    std::vector<std::uint32_t> first(r.vertices.size() + 1, 0), around;
    for (std::size_t i = 0; i < 4 * P; ++i)
        if (r.corner_vertex[i] != kNoVertex) ++first[r.corner_vertex[i] + 1];
    for (std::size_t v = 0; v < r.vertices.size(); ++v) first[v + 1] += first[v];
    around.resize(first.back());
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t i = 0; i < 4 * P; ++i)
        if (r.corner_vertex[i] != kNoVertex) around[fill[r.corner_vertex[i]]++] = std::uint32_t(i / 4);
    const float cos_crease = std::cos(crease_degrees * 3.14159265f / 180.0f);
    offsets_.assign(4 * P + 1, 0);
    for (std::uint32_t p = 0; p < P; ++p) {
        const AnimationPatch& pp = r.patches[p];
        for (std::uint32_t c = 0; c < 4; ++c) {
            const std::size_t i = 4 * std::size_t(p) + c;
            if (c < pp.n_corners) {
                const std::uint32_t v = r.corner_vertex[i];
                float total = 0.0f;
                const std::size_t begin = neighbours_.size();
                for (std::uint32_t k = first[v]; k < first[v + 1]; ++k) {
                    const std::uint32_t q = around[k];
                    const AnimationPatch& qq = r.patches[q];
                    if (q != p && (glm::dot(qq.normal, pp.normal) < cos_crease ||
                                   qq.reflectance != pp.reflectance || qq.emission != pp.emission))
                        continue;
                    if (!shares_light(cover(p), cover(q))) continue;
                    neighbours_.push_back(q);
                    weights_.push_back(qq.area);
                    total += qq.area;
                }
                if (neighbours_.size() == begin) {  // a part-covered patch alone in the open
                    neighbours_.push_back(p);
                    weights_.push_back(pp.area);
                    total = pp.area;
                }
                for (std::size_t k = begin; k < weights_.size(); ++k)
                    weights_[k] = total > 0.0f ? weights_[k] / total : 1.0f / float(weights_.size() - begin);
            }
            offsets_[i + 1] = static_cast<std::uint32_t>(neighbours_.size());
        }
    }
}

void VertexRadiosity::evaluate(const RadiosityAnimation& r, int f, std::vector<glm::vec3>& out) const {
    const std::size_t P = r.patches.size();
    out.assign(4 * P, glm::vec3(0.0f));
    const float* b = r.frame_radiosity(f);
    for (std::size_t i = 0; i < 4 * P; ++i) {
        glm::vec3 s(0.0f);
        for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
            const float* q = b + std::size_t(neighbours_[k]) * 3;
            s += weights_[k] * glm::vec3(q[0], q[1], q[2]);
        }
        out[i] = s;
    }
}

bool VertexRadiosity::same_average(std::size_t a, std::size_t b) const {
    const std::uint32_t n = offsets_[a + 1] - offsets_[a];
    if (n != offsets_[b + 1] - offsets_[b]) return false;
    for (std::uint32_t k = 0; k < n; ++k)
        if (neighbours_[offsets_[a] + k] != neighbours_[offsets_[b] + k] ||
            weights_[offsets_[a] + k] != weights_[offsets_[b] + k])
            return false;
    return true;
}

std::uint64_t VertexRadiosity::average_hash(std::size_t corner) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t k = offsets_[corner]; k < offsets_[corner + 1]; ++k) {
        std::uint32_t w;
        std::memcpy(&w, &weights_[k], 4);
        h = (h ^ neighbours_[k]) * 1099511628211ull;
        h = (h ^ w) * 1099511628211ull;
    }
    return h;
}

}  // namespace mflm
