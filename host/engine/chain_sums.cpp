// chain_sums.cpp — a chain's radiosity (pools sharing their irradiance) and the chains' sums.
#include "engine/chain_sums.h"

#include <algorithm>
#include <cmath>

#include "util/parallel.h"

namespace mflm {
namespace {

// One chain's radiosity at the solve's frame (or state) `frame`, [patch][rgb], from the
// accumulated power there (acc, [patch][rgb]): B = E + accumulated / A, except that the pieces of
// a pool (PatchScene::pool; pool_members from pool_sizes) share their irradiance (accumulated /
// reflectance, over the pool's area), each reflecting it with its own reflectance.
void chain_radiosity(const PatchScene& ps, const std::vector<std::uint32_t>& pool_members,
                     const double* acc, int frame, std::vector<double>& b,
                     std::vector<double>& incident, std::vector<double>& area) {
    const std::size_t P = ps.patch_count();
    b.resize(3 * P);
    for (std::size_t p = 0; p < P; ++p) {
        const double a = double(ps.area_at(p, frame));  // (0: a deforming part scaled to nothing)
        for (int c = 0; c < 3; ++c)
            b[3 * p + std::size_t(c)] = double(ps.emission_at(p, frame)[c]) +
                                        (a > 0.0 ? acc[3 * p + std::size_t(c)] / a : 0.0);
    }
    if (pool_members.empty()) return;
    incident.assign(3 * P, 0.0);
    area.assign(3 * P, 0.0);
    for (std::size_t p = 0; p < P; ++p) {
        const std::size_t root = ps.pool[p];
        if (pool_members[root] < 2) continue;  // a patch not cut keeps its own estimate
        for (int c = 0; c < 3; ++c) {
            const double rho = ps.reflectance_at(p, frame)[c];
            if (!(rho > 0.0)) continue;
            incident[3 * root + std::size_t(c)] += acc[3 * p + std::size_t(c)] / rho;
            area[3 * root + std::size_t(c)] += double(ps.area[p]);
        }
    }
    for (std::size_t p = 0; p < P; ++p) {
        const std::size_t root = ps.pool[p];
        if (pool_members[root] < 2) continue;
        for (int c = 0; c < 3; ++c) {
            const double rho = ps.reflectance_at(p, frame)[c];
            const std::size_t at = 3 * root + std::size_t(c);
            if (rho > 0.0 && area[at] > 0.0)
                b[3 * p + std::size_t(c)] = double(ps.emission_at(p, frame)[c]) + rho * incident[at] / area[at];
        }
    }
}

}  // namespace

// Patches in each pool (PatchScene::pool), by its first patch; empty when nothing is pooled.
std::vector<std::uint32_t> pool_sizes(const PatchScene& ps) {
    const std::size_t P = ps.patch_count();
    if (ps.pool.size() != P) return {};
    std::vector<std::uint32_t> members(P, 0);
    bool pooled = false;
    for (std::size_t p = 0; p < P; ++p) {
        ++members[ps.pool[p]];
        pooled |= ps.pool[p] != p;
    }
    if (!pooled) members.clear();
    return members;
}

void ChainSums::add_chain(const PatchScene& ps, const std::vector<std::uint32_t>& pool_members,
                          const MultipathCounters& counters, int frame_offset, float* kept, int threads) {
    const std::size_t n = 3 * ps.patch_count();
    const int F = counters.frames(), blocks = (F + kFramesAtOnce - 1) / kFramesAtOnce;
    // blocks of frames, read from the counters together, dealt over the threads (each frame's
    // sums its own)
    run_on_threads(std::max(1, std::min(threads, blocks)), [&](int t) {
        const int T = std::max(1, std::min(threads, blocks));
        // (no more frames' columns than there are frames: a one-frame solve's 8 would be 3.5 MB
        // of fresh pages for a 20k-patch room)
        std::vector<double> acc(std::size_t(std::min(F, kFramesAtOnce)) * n), b, incident, area;
        std::vector<float> rounded(kept ? 0 : n);
        for (int blk = t; blk < blocks; blk += T) {
            const int f0 = blk * kFramesAtOnce, f1 = std::min(F, f0 + kFramesAtOnce);
            counters.accumulated_frames(f0, f1, acc.data());
            for (int f = f0; f < f1; ++f) {
                chain_radiosity(ps, pool_members, acc.data() + std::size_t(f - f0) * n, frame_offset + f, b, incident,
                                area);
                float* out = kept ? kept + std::size_t(f) * n : rounded.data();
                for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(b[i]);
                add(out, std::size_t(f) * n, n);
            }
        }
    });
}

void ChainSums::add(const float* b, std::size_t at, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        const double v = double(b[i]);
        sum[at + i] += v;
        sumsq[at + i] += v * v;
    }
}

void ChainSums::finish_into(double M, float* mean_out, float* standard_error, int threads) const {
    const std::size_t n = sum.size();
    const int T = std::max(1, threads);
    run_on_threads(T, [&](int t) { finish_range(M, mean_out, standard_error, n * std::size_t(t) / std::size_t(T),
                                                n * std::size_t(t + 1) / std::size_t(T)); });
}

void ChainSums::finish_range(double M, float* mean_out, float* standard_error, std::size_t begin,
                             std::size_t end) const {
    for (std::size_t i = begin; i < end; ++i) {
        const double mean = sum[i] / M;
        mean_out[i] = static_cast<float>(mean);
        if (M > 1 && standard_error) {
            const double var = std::max(0.0, (sumsq[i] - M * mean * mean) / (M - 1.0));
            standard_error[i] = static_cast<float>(std::sqrt(var / M));
        }
    }
}

}  // namespace mflm
