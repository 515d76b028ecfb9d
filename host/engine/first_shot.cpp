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
#include "util/bytes.h"
#include "util/error.h"

namespace mflm {

std::vector<std::uint8_t> first_shot_emitters(const PatchScene& ps) {
    std::vector<std::uint8_t> out(ps.patch_count(), 0);
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        out[p] = ps.group[p] < 0 && glm::any(glm::greaterThan(ps.emission[p], glm::vec3(0.0f)));
    return out;
}

namespace {

// What the first shot shoots from: an emitting static patch, or a punctual light. A moving light
// is shot at every frame of the pass with rays of its own (light_stream), each lighting its frame
// alone; the rest is shot once for every frame.
struct ShotSource {
    std::uint32_t patch = kNoReceiver;  // or the light:
    int light = -1;
    double power = 0.0;  // W, channels summed: its share of the rays (a light's, an animated emitter's greatest)
    bool per_frame = false;
};

// A run of rays from one source at one frame (-1: every frame), flat index [flat, flat + count),
// generator indices first_ray + [index, index + count).
struct RaySegment {
    std::size_t source = 0;
    int frame = -1;
    std::uint64_t flat = 0, count = 0, index = 0;
};

// The generator stream of a light's rays at frame f: drawn from its place and direction there,
// so that a frame gets the same rays whichever frames are solved with it (a light still over
// the frames of a solve, moving over those of another, shines alike where it stands alike).
// Streams 0, 1 and 2 are the global lines', the emitters' and the chain-end receivers'
// (patch_rays.cpp).
mf_u32 light_stream(const LightSource& light, int f) {
    float pose[6];
    for (int a = 0; a < 3; ++a) {
        pose[a] = light.position[std::size_t(f)][a] + 0.0f;  // (-0 as +0)
        pose[3 + a] = light.direction[std::size_t(f)][a] + 0.0f;
    }
    const std::uint64_t h = fnv1a(reinterpret_cast<const unsigned char*>(pose), sizeof pose);
    return 3u + static_cast<mf_u32>(h % 0x7ffffff0u);
}

std::vector<ShotSource> shot_sources(const PatchScene& ps, const std::vector<std::uint8_t>& emitters) {
    std::vector<ShotSource> out;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        if (!emitters[p]) continue;
        const double phi = double(ps.area[p]) * double(ps.emission[p].x + ps.emission[p].y + ps.emission[p].z);
        if (phi > 0.0) out.push_back({static_cast<std::uint32_t>(p), -1, phi, false});
    }
    for (std::size_t l = 0; l < ps.lights.size(); ++l)
        out.push_back({kNoReceiver, int(l), ps.lights[l].share_power, ps.lights[l].varies});
    return out;
}

// The rays of every source, in proportion to its power (at least one each): a still source's
// once, a moving light's at each of the k frames. Empty when there is nothing to shoot.
std::vector<RaySegment> ray_segments(const std::vector<ShotSource>& sources, std::uint64_t rays, int k) {
    double total = 0.0;
    for (const auto& src : sources) total += src.power;
    std::vector<RaySegment> segments;
    if (rays == 0 || !(total > 0.0)) return segments;
    std::uint64_t flat = 0, index = 0;
    for (std::size_t s = 0; s < sources.size(); ++s) {
        if (!(sources[s].power > 0.0)) continue;
        const std::uint64_t n = std::max<std::uint64_t>(
            1, static_cast<std::uint64_t>(std::llround(double(rays) * sources[s].power / total)));
        for (int f = sources[s].per_frame ? 0 : -1; f < (sources[s].per_frame ? k : 0); ++f) {
            segments.push_back({s, f, flat, n, index});
            flat += n;
        }
        index += n;
    }
    return segments;
}

}  // namespace

FirstShotCounts first_shot(const PatchScene& ps, LineBatcher& batcher, std::uint64_t seed,
                           std::uint64_t first_ray, std::uint64_t rays, double global_lines,
                           const std::vector<std::uint8_t>& emitters, const PatchRoles& roles,
                           MultipathCounters& counters, int frame_offset, std::uint32_t batch,
                           StageTimes& times, const std::function<void(std::uint64_t)>& progress) {
    FirstShotCounts out;
    const std::vector<ShotSource> sources = shot_sources(ps, emitters);
    const int k = counters.frames();
    const std::vector<RaySegment> segments = ray_segments(sources, rays, k);
    if (segments.empty()) return out;
    const std::uint64_t n_rays = segments.back().flat + segments.back().count;
    out.rays = n_rays;
    const float reach = 2.0f * ps.radius;
    const bool per_frame = std::any_of(sources.begin(), sources.end(), [](const ShotSource& s) { return s.per_frame; });
    const double crossing_area = ps.box_area() / (2.0 * global_lines);  // S / (2N)

    // A batch of rays: made on the host, then intersected. The next batch is made and
    // intersected on a worker while this one's power is deposited (the deposit and the making
    // run on one core each); only the worker touches the batcher until it is joined.
    struct RayBatch {
        std::uint64_t n = 0;
        std::vector<MfLine> lines;
        std::vector<std::uint32_t> segment;
        std::vector<std::uint32_t> from;  // per ray: the patch it leaves (kNoReceiver: a light)
        std::vector<glm::vec3> power;
        std::vector<std::uint32_t> frame;  // per ray: its frame, when some source is shot per frame
        BatchHits bh;
        StageTimes inner;
        double making = 0.0;
    };
    auto make_batch = [&](RayBatch& rb, std::uint64_t first) {
        const auto t0 = std::chrono::steady_clock::now();
        const std::uint64_t n = std::min<std::uint64_t>(batch, n_rays - first);
        rb.n = n;
        std::size_t sg = static_cast<std::size_t>(
            std::upper_bound(segments.begin(), segments.end(), first,
                             [](std::uint64_t v, const RaySegment& x) { return v < x.flat; }) -
            segments.begin() - 1);
        rb.lines.resize(n);
        rb.segment.resize(n);
        rb.from.resize(n);
        rb.power.resize(n);
        rb.frame.resize(per_frame ? n : 0);
        for (std::uint64_t r = 0; r < n; ++r) {
            const std::uint64_t ray = first + r;
            while (segments[sg].flat + segments[sg].count <= ray) ++sg;
            const RaySegment& seg = segments[sg];
            const ShotSource& src = sources[seg.source];
            const std::uint64_t at = seg.index + (ray - seg.flat);
            MfRandom rng;
            if (src.light < 0) {
                mf_random_init(&rng, first_ray + at, 1u, static_cast<mf_u32>(seed), static_cast<mf_u32>(seed >> 32));
                rb.lines[r] = cosine_ray(ps, src.patch, rng, reach);
                rb.power[r] = ps.emission[src.patch] * ps.area[src.patch] / float(seg.count);
            } else {
                // a still light shines from its place at the range's first frame
                const LightSource& light = ps.lights[std::size_t(src.light)];
                const int at_frame = seg.frame < 0 ? 0 : frame_offset + seg.frame;
                mf_random_init(&rng, first_ray + at, light_stream(light, at_frame), static_cast<mf_u32>(seed),
                               static_cast<mf_u32>(seed >> 32));
                rb.lines[r] = light.ray(at_frame, ps.centre, ps.radius, rng, double(seg.count), &rb.power[r]);
            }
            rb.segment[r] = static_cast<std::uint32_t>(sg);
            rb.from[r] = src.patch;  // (kNoReceiver for a light)
            if (per_frame) rb.frame[r] = seg.frame < 0 ? MF_EVERY_FRAME : std::uint32_t(seg.frame);
        }
        rb.making = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rb.inner = StageTimes{};
        batcher.run_given(rb.lines, rb.from, rb.bh, rb.inner, per_frame ? &rb.frame : nullptr);
    };
    RayBatch cur, next;
    std::vector<MfHit> frame_dyn, merged;
    std::future<void> ahead;  // (declared last: destroyed, so joined, first)
    ahead = std::async(std::launch::async, make_batch, std::ref(next), std::uint64_t(0));
    for (std::uint64_t first = 0; first < n_rays; first += batch) {
        ahead.get();  // rethrows what the worker threw
        std::swap(cur, next);
        if (first + batch < n_rays)
            ahead = std::async(std::launch::async, make_batch, std::ref(next), first + batch);
        const BatchHits& bh = cur.bh;
        times.line_generation += cur.making;
        const auto t1 = std::chrono::steady_clock::now();
        for (std::uint64_t r = 0; r < cur.n; ++r) {
            const RaySegment& seg = segments[cur.segment[r]];
            const std::uint32_t e = sources[seg.source].patch;  // kNoReceiver: a light
            const glm::vec3 phi = cur.power[r];
            // The ray's first place past the emitter, clustered as on the global lines
            // (visibility_list.h): its front-met side receives -- the representative takes the
            // power, the other front-met copies are mirrors -- and a place met only from behind
            // takes nothing. A face's two sides meet the ray at one place in either order, so a
            // double-sided face met from behind still receives through its other side's patch.
            // A moving light's ray lights its own frame only.
            for_each_frame_list(bh, r, k, frame_dyn, merged, [&](const MfHit* b, const MfHit* end,
                                                                 int fa, int fb) {
                if (seg.frame >= 0) {
                    fa = std::max(fa, seg.frame);
                    fb = std::min(fb, seg.frame + 1);
                    if (fa >= fb) return;
                }
                const Place place = first_place(b, end, e, roles);
                const MfHit* to = place.to;
                if (!to) return;  // the void, or a back face
                const std::uint32_t j = to->patch_side & MF_PATCH_MASK;
                if (!roles.can_receive[j]) return;  // black: absorbed
                out.received += std::uint64_t(fb - fa);
                auto land = [&](int from, int to_frame, glm::vec3 power) {
                    counters.deposit(j, from, to_frame, power, float(crossing_area / double(ps.area[j])));
                    for (const MfHit* m = place.begin; m != place.end; ++m) {
                        const std::uint32_t p = m->patch_side & MF_PATCH_MASK;
                        if (m != to && (m->patch_side & MF_FRONT_BIT) && roles.can_receive[p] && past(*m, e))
                            counters.deposit_mirror(p, from, to_frame, power);
                    }
                };
                // an animated emitter's ray carries its emission of each frame
                if (e == kNoReceiver || ps.material_frames.row_of(e) < 0) land(fa, fb, phi);
                else
                    for (int f = fa; f < fb; ++f)
                        land(f, f + 1, ps.emission_at(e, frame_offset + f) * ps.area[e] / float(seg.count));
            });
        }
        times.first_shot += cur.inner.intersect + cur.inner.merge +
                            std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        if (progress) progress(first + cur.n);
    }
    counters.end_deposits();
    return out;
}

}  // namespace mflm
