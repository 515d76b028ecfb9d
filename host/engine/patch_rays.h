// patch_rays.h — rays shot from patches: a uniform point and a cosine-distributed direction (the
// way a uniformly random global line crosses a patch), intersected as lines, and the first place
// each meets at every frame. The first shot sends emitters' power along them; the chain's end
// draws a fair receiver with them for a patch whose only crossing brought its power.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/line_batch.h"
#include "engine/patch_scene.h"
#include "engine/visibility_list.h"

namespace mflm {

// The ray from a uniform point of static patch p in a cosine-distributed direction, as the
// segment of length `reach` the all-hits kernels take for a line.
inline MfLine cosine_ray(const PatchScene& ps, std::uint32_t p, MfRandom& rng, float reach) {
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
    const float u1 = mf_random_uniform(&rng), phi = 6.28318530717958647692f * mf_random_uniform(&rng);  // 2 pi
    const float r = std::sqrt(u1);
    const glm::vec3 d = t * (r * std::cos(phi)) + bt * (r * std::sin(phi)) + n * std::sqrt(1.0f - u1);
    MfLine l;
    for (int ax = 0; ax < 3; ++ax) {
        l.o[ax] = o[ax];
        l.d[ax] = reach * d[ax];
    }
    return l;
}

// The first place past patch `from` along a sorted list, clustered as on the global lines
// (visibility_list.h): the hits [begin, end) of that place and its front-met representative `to`
// (null: the void, or a place met only from behind).
struct Place {
    const MfHit* begin = nullptr;
    const MfHit* end = nullptr;
    const MfHit* to = nullptr;
};

// A hit far enough along the ray not to be patch `from` itself (or its coincident back side).
// From a punctual light (from == kNoReceiver) a surface the light sits on stops the rays that go
// into it (met from behind) and lets those that leave its front go.
inline bool past(const MfHit& h, std::uint32_t from) {
    if (from == kNoReceiver) return h.t > MF_SOURCE_T || !(h.patch_side & MF_FRONT_BIT);
    return h.t > MF_SOURCE_T && (h.patch_side & MF_PATCH_MASK) != from;
}

inline Place first_place(const MfHit* b, const MfHit* end, std::uint32_t from,
                         const PatchRoles& roles) {
    Place out;
    while (b != end && !past(*b, from)) ++b;
    if (b == end) return out;  // the void
    out.begin = b;
    out.end = cluster_end(b, end, roles);
    const MfHit* to = cluster_representative(b, out.end, true, roles);
    out.to = to == out.end ? nullptr : to;  // null: a back face
    return out;
}

// Calls visit(begin, end, fa, fb) with ray r's sorted list for frames [fa, fb): the static hits
// alone over the frames no moving object meets it, the merged list at each frame one does.
template <class Visit>
void for_each_frame_list(const BatchHits& bh, std::uint64_t r, int frames,
                         std::vector<MfHit>& frame_dyn, std::vector<MfHit>& merged, Visit&& visit) {
    const MfHit* sb = bh.static_hits.data() + bh.static_offsets[r];
    const MfHit* se = bh.static_hits.data() + bh.static_offsets[r + 1];
    const FrameHit* dyn = bh.dynamic_hits.data() + bh.dynamic_offsets[r];
    const FrameHit* dyn_end = bh.dynamic_hits.data() + bh.dynamic_offsets[r + 1];
    int f = 0;
    while (f < frames) {
        const int next_dyn = dyn != dyn_end ? std::min<int>(int(dyn->frame), frames) : frames;
        if (next_dyn > f) {
            visit(sb, se, f, next_dyn);
            f = next_dyn;
            continue;
        }
        frame_dyn.clear();
        while (dyn != dyn_end && int(dyn->frame) == f) frame_dyn.push_back((dyn++)->hit);
        merge_lists(sb, std::size_t(se - sb), frame_dyn.data(), frame_dyn.size(), merged);
        visit(merged.data(), merged.data() + merged.size(), f, f + 1);
        ++f;
    }
}

// One ray from each of `sources` (static patches), patch p's drawn from the counter-based
// generator (stream 2, index first_ray + p: the same ray whichever frames are solved and
// whichever other patches draw): the patch its first place gives at each of `frames` frames,
// [source][frame] (kNoReceiver: the void, a place met from behind, or a patch that absorbs all).
std::vector<std::uint32_t> draw_receivers(const PatchScene& ps, const PatchRoles& roles,
                                          LineBatcher& batcher,
                                          std::uint64_t seed, std::uint64_t first_ray,
                                          const std::vector<std::uint32_t>& sources, int frames,
                                          std::uint32_t batch, StageTimes& times);

}  // namespace mflm
