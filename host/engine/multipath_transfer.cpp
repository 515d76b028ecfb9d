// multipath_transfer.cpp — the per-line update of the global multi-path method (Sbert et al.),
// one independent solution per frame.
#include "engine/multipath_transfer.h"

#include "util/error.h"

namespace mflm {

MultipathCounters::MultipathCounters(std::size_t patches, int frames, std::vector<float> exit,
                                     std::vector<float> reflectance)
    : patches_(patches), frames_(frames), exit_(std::move(exit)), rho_(std::move(reflectance)),
      unshot_(patches * std::size_t(frames) * 3, 0.0f),
      acc_(patches * std::size_t(frames) * 3, 0.0f) {
    MFLM_CHECK(exit_.size() == 3 * patches && rho_.size() == 3 * patches,
               exit_.size() << " exit, " << rho_.size() << " reflectance values for " << patches);
}

void MultipathCounters::apply(const Send* sends, std::size_t n, int fa, int fb,
                              std::vector<float>& scratch) {
    if (n == 0 || fb <= fa) return;
    const std::size_t w = std::size_t(fb - fa) * 3;
    const std::size_t stride = std::size_t(frames_) * 3;
    const std::size_t off = std::size_t(fa) * 3;
    if (scratch.size() < n * w) scratch.resize(n * w);
    float* T = scratch.data();
    // 1. every crossing sends from the counters as they were before this line
    for (std::size_t s = 0; s < n; ++s) {
        const std::size_t i = sends[s].from;
        const float e0 = exit_[3 * i], e1 = exit_[3 * i + 1], e2 = exit_[3 * i + 2];
        float* __restrict t = T + s * w;
        const float* __restrict u = unshot_.data() + i * stride + off;
        for (std::size_t x = 0; x < w; x += 3) {
            t[x] = e0 + u[x];
            t[x + 1] = e1 + u[x + 1];
            t[x + 2] = e2 + u[x + 2];
        }
    }
    for (std::size_t s = 0; s < n; ++s) {
        float* __restrict u = unshot_.data() + std::size_t(sends[s].from) * stride + off;
        for (std::size_t x = 0; x < w; ++x) u[x] = 0.0f;
    }
    // 2. then delivered: received or lost
    for (std::size_t s = 0; s < n; ++s) {
        const std::uint32_t j = sends[s].to;
        if (j == kNoReceiver) continue;
        const float r0 = rho_[3 * j], r1 = rho_[3 * j + 1], r2 = rho_[3 * j + 2];
        const float* __restrict t = T + s * w;
        float* __restrict u = unshot_.data() + std::size_t(j) * stride + off;
        float* __restrict a = acc_.data() + std::size_t(j) * stride + off;
        for (std::size_t x = 0; x < w; x += 3) {
            const float p0 = r0 * t[x], p1 = r1 * t[x + 1], p2 = r2 * t[x + 2];
            u[x] += p0;
            u[x + 1] += p1;
            u[x + 2] += p2;
            a[x] += p0;
            a[x + 1] += p1;
            a[x + 2] += p2;
        }
    }
}

}  // namespace mflm
