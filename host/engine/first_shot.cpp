// first_shot.cpp — emitter rays as lines through the same kernels: the ray from a point p on an
// emitter is the segment p .. p + 2R d, so the all-hits kernels serve it unchanged, and its first
// hit past the emitter (per frame) is the receiver.
#include "engine/first_shot.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>

#include "engine/patch_rays.h"
#include "engine/visibility_list.h"
#include "util/error.h"

namespace mflm {

std::vector<std::uint8_t> first_shot_emitters(const PatchScene& ps) {
    std::vector<std::uint8_t> out(ps.patch_count(), 0);
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        out[p] = ps.group[p] < 0 && glm::any(glm::greaterThan(ps.emission[p], glm::vec3(0.0f)));
    return out;
}

FirstShotCounts first_shot(const PatchScene& ps, LineBatcher& batcher, std::uint64_t seed,
                           std::uint64_t first_ray, std::uint64_t rays, double global_lines,
                           const std::vector<std::uint8_t>& emitters,
                           MultipathCounters& counters, std::uint32_t batch, StageTimes& times,
                           const std::function<void(std::uint64_t)>& progress) {
    FirstShotCounts out;
    // rays per emitter in proportion to its power; every emitter gets at least one
    std::vector<std::uint32_t> ids;
    std::vector<double> power;
    double total = 0.0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        if (!emitters[p]) continue;
        double phi = double(ps.area[p]) * double(ps.emission[p].x + ps.emission[p].y + ps.emission[p].z);
        if (!(phi > 0.0)) continue;
        ids.push_back(static_cast<std::uint32_t>(p));
        power.push_back(phi);
        total += phi;
    }
    if (ids.empty() || rays == 0) return out;
    std::vector<std::uint64_t> start(ids.size() + 1, 0);  // rays of emitter k: [start[k], start[k+1])
    for (std::size_t k = 0; k < ids.size(); ++k)
        start[k + 1] = start[k] + std::max<std::uint64_t>(
                                      1, static_cast<std::uint64_t>(std::llround(double(rays) * power[k] / total)));
    const std::uint64_t n_rays = start.back();
    out.rays = n_rays;
    const float reach = 2.0f * ps.radius;
    const double crossing_area = ps.box_area() / (2.0 * global_lines);  // S / (2N)
    const int k = counters.frames();

    // A batch of rays: made on the host, then intersected. The next batch is made and
    // intersected on a worker while this one's power is deposited (the deposit and the making
    // run on one core each); only the worker touches the batcher until it is joined.
    struct RayBatch {
        std::uint64_t n = 0;
        std::vector<MfLine> lines;
        std::vector<std::uint32_t> from;
        BatchHits bh;
        StageTimes inner;
        double making = 0.0;
    };
    auto make_batch = [&](RayBatch& rb, std::uint64_t first) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::uint64_t n = std::min<std::uint64_t>(batch, n_rays - first);
        rb.n = n;
        std::size_t em = static_cast<std::size_t>(
            std::upper_bound(start.begin(), start.end(), first) - start.begin() - 1);
        rb.lines.resize(n);
        rb.from.resize(n);
        for (std::uint64_t r = 0; r < n; ++r) {
            const std::uint64_t ray = first + r;
            while (start[em + 1] <= ray) ++em;
            const std::uint32_t p = ids[em];
            MfRandom rng;
            mf_random_init(&rng, first_ray + ray, 1u, static_cast<mf_u32>(seed),
                           static_cast<mf_u32>(seed >> 32));
            rb.lines[r] = cosine_ray(ps, p, rng, reach);
            rb.from[r] = p;
        }
        rb.making = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rb.inner = StageTimes{};
        batcher.run_given(rb.lines, rb.bh, rb.inner);
    };
    RayBatch cur, next;
    std::vector<MfHit> frame_dyn, merged;
    const PatchRoles roles = patch_roles(ps);
    std::future<void> ahead;  // (declared last: destroyed, so joined, first)
    ahead = std::async(std::launch::async, make_batch, std::ref(next), std::uint64_t(0));
    for (std::uint64_t first = 0; first < n_rays; first += batch) {
        ahead.get();  // rethrows what the worker threw
        std::swap(cur, next);
        if (first + batch < n_rays)
            ahead = std::async(std::launch::async, make_batch, std::ref(next), first + batch);
        const std::uint64_t n = cur.n;
        const std::vector<std::uint32_t>& from = cur.from;
        const BatchHits& bh = cur.bh;
        times.line_generation += cur.making;
        auto t1 = std::chrono::steady_clock::now();
        for (std::uint64_t r = 0; r < n; ++r) {
            const std::uint32_t e = from[r];
            std::size_t kidx = static_cast<std::size_t>(
                std::upper_bound(start.begin(), start.end(), first + r) - start.begin() - 1);
            const glm::vec3 phi = ps.emission[e] * ps.area[e] /
                                  float(start[kidx + 1] - start[kidx]);
            // The ray's first place past the emitter, clustered as on the global lines
            // (visibility_list.h): its front-met side receives -- the representative takes the
            // power, the other front-met copies are mirrors -- and a place met only from behind
            // takes nothing. A face's two sides meet the ray at one place in either order, so a
            // double-sided face met from behind still receives through its other side's patch.
            for_each_frame_list(bh, r, k, frame_dyn, merged, [&](const MfHit* b, const MfHit* end,
                                                                 int fa, int fb) {
                const Place place = first_place(b, end, e, roles);
                const MfHit* to = place.to;
                if (!to) return;  // the void, or a back face
                const std::uint32_t j = to->patch_side & MF_PATCH_MASK;
                if (!roles.can_receive[j]) return;  // black: absorbed
                counters.deposit(j, fa, fb, phi, float(crossing_area / double(ps.area[j])));
                out.received += std::uint64_t(fb - fa);
                for (const MfHit* m = place.begin; m != place.end; ++m) {
                    const std::uint32_t p = m->patch_side & MF_PATCH_MASK;
                    if (m != to && (m->patch_side & MF_FRONT_BIT) && roles.can_receive[p] &&
                        past(*m, e))
                        counters.deposit_mirror(p, fa, fb, phi);
                }
            });
        }
        times.first_shot += cur.inner.intersect + cur.inner.merge +
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        if (progress) progress(first + n);
    }
    counters.end_deposits();
    return out;
}

}  // namespace mflm
