// patch_rays.cpp — cosine rays from patches and the first place they meet.
#include "engine/patch_rays.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mflm {


std::vector<std::uint32_t> draw_receivers(const PatchScene& ps, const PatchRoles& roles,
                                          LineBatcher& batcher,
                                          std::uint64_t seed, std::uint64_t first_ray,
                                          const std::vector<std::uint32_t>& sources, int frames,
                                          std::uint32_t batch, StageTimes& times) {
    const std::size_t F = std::size_t(frames);
    std::vector<std::uint32_t> out(sources.size() * F, kNoReceiver);
    const float reach = 2.0f * ps.radius;
    std::vector<MfLine> lines;
    std::vector<std::uint32_t> from;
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
        from.assign(sources.begin() + std::ptrdiff_t(first), sources.begin() + std::ptrdiff_t(first + n));
        batcher.run_given(lines, from, bh, inner);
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
