// chain_sums.h — from a finished chain's counters to radiosity, and the chains' sums from which
// the answer (their mean) and each patch's standard error (their spread) come.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/multipath_transfer.h"
#include "engine/patch_scene.h"

namespace mflm {

// Patches in each pool (PatchScene::pool), by its first patch; empty when nothing is pooled.
std::vector<std::uint32_t> pool_sizes(const PatchScene& ps);

// The sums over chains of B and B^2 of one pass's frames, [frame of the pass][patch][rgb].
struct ChainSums {
    std::vector<double> sum, sumsq;
    explicit ChainSums(std::size_t n = 0) : sum(n, 0.0), sumsq(n, 0.0) {}
    // A finished chain's radiosity, frames [frame_offset, frame_offset + counters.frames()): B =
    // E + accumulated / A, except that the pieces of a pool (pool_members from pool_sizes) share
    // their irradiance (accumulated / reflectance, over the pool's area), each reflecting it with
    // its own reflectance.
    // The chain's radiosity is rounded to float before it is summed (what a chain part keeps:
    // `kept`, [frame of the pass][patch][rgb], when not null), so parts pool exactly.
    // Frames split over `threads` threads (the result does not depend on it).
    void add_chain(const PatchScene& ps, const std::vector<std::uint32_t>& pool_members,
                   const MultipathCounters& counters, int frame_offset, float* kept = nullptr, int threads = 1);
    static constexpr int kFramesAtOnce = 8;
    // One chain's radiosity b[0 .. n) added at sum[at ..): the chains are summed in chain order,
    // here as in mflm merge, so the pooled mean of parts is the one-process mean to the bit.
    void add(const float* b, std::size_t at, std::size_t n);
    // The mean of `chains` chains into mean[0 .. sum.size()), and (chains > 1, standard_error
    // not null) its standard error from their spread.
    // (values split over `threads` threads)
    void finish_into(double chains, float* mean, float* standard_error, int threads = 1) const;

private:
    void finish_range(double chains, float* mean, float* standard_error, std::size_t begin, std::size_t end) const;
};

}  // namespace mflm
