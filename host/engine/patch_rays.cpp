// patch_rays.cpp — cosine rays from patches and the first place they meet.
#include "engine/patch_rays.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mflm {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

}  // namespace

MfLine cosine_ray(const PatchScene& ps, std::uint32_t p, MfRandom& rng, float reach) {
    const PatchPolygon& poly = ps.polygon[p];
    // a uniform point: pick the triangle of the patch by area, then barycentric
    glm::vec3 a = poly.corners[0], b = poly.corners[1], c = poly.corners[2];
    if (poly.n_corners == 4) {
        const float a1 = glm::length(glm::cross(b - a, c - a));
        const float a2 = glm::length(glm::cross(c - a, poly.corners[3] - a));
        if (mf_random_uniform(&rng) * (a1 + a2) >= a1) {
            b = c;
            c = poly.corners[3];
        }
    }
    const float su = std::sqrt(mf_random_uniform(&rng)), v = mf_random_uniform(&rng);
    const glm::vec3 o = a * (1.0f - su) + b * (su * (1.0f - v)) + c * (su * v);
    // a cosine-distributed direction about the normal
    const glm::vec3 n = ps.normal[p];
    glm::vec3 t = std::fabs(n.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(t, n));
    const glm::vec3 bt = glm::cross(n, t);
    const float u1 = mf_random_uniform(&rng), phi = kTwoPi * mf_random_uniform(&rng);
    const float r = std::sqrt(u1);
    const glm::vec3 d = t * (r * std::cos(phi)) + bt * (r * std::sin(phi)) + n * std::sqrt(1.0f - u1);
    MfLine l;
    for (int ax = 0; ax < 3; ++ax) {
        l.o[ax] = o[ax];
        l.d[ax] = reach * d[ax];
    }
    return l;
}

Place first_place(const MfHit* b, const MfHit* end, std::uint32_t from, const PatchRoles& roles) {
    Place out;
    while (b != end && !past(*b, from)) ++b;
    if (b == end) return out;  // the void
    out.begin = b;
    out.end = cluster_end(b, end);
    const MfHit* to = cluster_representative(b, out.end, true, roles);
    out.to = to == out.end ? nullptr : to;  // null: a back face
    return out;
}

std::vector<std::uint32_t> draw_receivers(const PatchScene& ps, LineBatcher& batcher,
                                          std::uint64_t seed, std::uint64_t first_ray,
                                          const std::vector<std::uint32_t>& sources, int frames,
                                          std::uint32_t batch, StageTimes& times) {
    const std::size_t F = std::size_t(frames);
    std::vector<std::uint32_t> out(sources.size() * F, kNoReceiver);
    const PatchRoles roles = patch_roles(ps);
    const float reach = 2.0f * ps.radius;
    std::vector<MfLine> lines;
    BatchHits bh;
    std::vector<MfHit> frame_dyn, merged;
    for (std::size_t first = 0; first < sources.size(); first += batch) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::size_t n = std::min<std::size_t>(batch, sources.size() - first);
        lines.resize(n);
        for (std::size_t r = 0; r < n; ++r) {
            MfRandom rng;
            mf_random_init(&rng, first_ray + sources[first + r], 2u, static_cast<mf_u32>(seed),
                           static_cast<mf_u32>(seed >> 32));
            lines[r] = cosine_ray(ps, sources[first + r], rng, reach);
        }
        StageTimes inner;
        batcher.run_given(lines, bh, inner);
        for (std::size_t r = 0; r < n; ++r) {
            const std::uint32_t from = sources[first + r];
            for_each_frame_list(bh, r, frames, frame_dyn, merged,
                                [&](const MfHit* b, const MfHit* e, int fa, int fb) {
                                    const MfHit* to = first_place(b, e, from, roles).to;
                                    if (!to) return;
                                    const std::uint32_t j = to->patch_side & MF_PATCH_MASK;
                                    if (!roles.can_receive[j]) return;
                                    std::fill(out.begin() + std::ptrdiff_t((first + r) * F + std::size_t(fa)),
                                              out.begin() + std::ptrdiff_t((first + r) * F + std::size_t(fb)), j);
                                });
        }
        times.transfer += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return out;
}

}  // namespace mflm
