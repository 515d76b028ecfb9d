// solver.h — one pass of global lines for the k frames of a range (the Multi-Frame Lighting
// Method), or k independent passes with the same lines (the baseline).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cl/cl_context.h"
#include "engine/line_batch.h"
#include "engine/multipath_transfer.h"
#include "engine/patch_scene.h"

namespace mflm {

struct SolverCheckpoint;

// How the global lines are made: through two uniform points on the
// bounding sphere, or as parallel bundles -- a uniform direction and a regular grid of
// bundle_side x bundle_side lines across the sphere -- intersected by rasterizing the triangles
// onto each bundle's grid (intersect_bundles.cl).
enum class LineSource { Sphere, Bundles };

struct SolveOptions {
    // lines that meet the scene's box (bundles: that many in expectation; the grid cells whose
    // lines miss it are empty lines, which cost nothing)
    std::uint64_t lines = 1000000;
    LineSource lines_from = LineSource::Bundles;
    // lines per side of a bundle; 0: cells about a patch wide (bundle_side_for), as accurate per
    // line as the sphere's; larger ones are faster and noisier (docs/benchmarks.md)
    std::uint32_t bundle_side = 0;
    std::uint64_t seed = 1;
    bool independent = false;
    int threads = 0;               // transfer threads; 0 = one per 24 frames, at most one per core
    std::uint32_t batch = 65536;   // lines per kernel launch
    // first-shot rays from static emitters, as a fraction of `lines` (0: emission travels on the
    // global lines only). 1 was the best error at equal time on the test-1 room
    // (docs/benchmarks.md).
    double first_shot = 1.0;
    // the lines (and first-shot rays) are split into up to this many independent chains of at
    // least 125k lines each; the answer is their mean and its standard error comes from their
    // spread (1 chain: no error estimate)
    int error_batches = 8;
    // a chain part: chains first_chain..last_chain (inclusive, 0-based; last_chain past the end:
    // to the last) of the chain_count(opt) the lines make. Chains are independent (disjoint lines
    // and rays, their own counters and chain-end receivers), so a part's chains are the whole
    // solve's; a part keeps each chain's radiosity (Solution::chain_radiosity) for mflm merge.
    std::uint64_t first_chain = 0, last_chain = ~std::uint64_t(0);
    // the last fraction of each chain's lines injects no emission and only carries on the power
    // still unshot (multi-path rule), so little is left unshot at the chain's end
    double flush = 0.125;
    // frames solved together: 0 = all of them in one pass; K = groups of K frames solved in turn,
    // each with the same lines (so a group's frames equal the ungrouped solve's exactly).
    // --independent is group = 1.
    int group = 0;
    // the transfer: global multi-path (one pass) or global transfer (Jacobi iterations over the
    // same lines, stored after the first pass, until a bounce carries under 1e-5 of the first)
    TransferRule transfer = TransferRule::MultiPath;
    int max_iterations = 30;
    // bytes the solve's own tables may take (engine/memory_plan.h); 0: default_memory_limit_bytes().
    // The caller plans the group to fit (run_solve_job); solve() refuses a group that cannot.
    std::uint64_t memory_limit = 0;
    // called after each batch with the fraction done (0..1)
    std::function<void(double)> progress;
    // called wherever the solve could stop and later go on exactly (after every batch of lines
    // under the multi-path rule, after every chain under Jacobi); `snapshot` makes the state.
    // The caller decides whether to save it, and may throw to stop the solve.
    std::function<void(const std::function<SolverCheckpoint()>& snapshot)> at_boundary;
    // go on from this state (made by a solve of the same scene and options) instead of the start
    const SolverCheckpoint* resume = nullptr;
};

struct SolveCounts {
    std::uint64_t lines = 0;
    std::uint64_t static_hits = 0;
    std::uint64_t dynamic_hits = 0;
    std::uint64_t motion_volume_lines = 0;  // lines that crossed a motion volume
    std::uint64_t overflow_lines = 0;       // redone by the host reference
    std::uint64_t sends = 0;
    std::uint64_t first_shot_rays = 0;  // per pass
    std::uint64_t lost_sends = 0;       // static-list sends that met the void or a back face
    std::uint64_t iterations = 0;       // Jacobi: further passes over the stored lines
    SolveCounts& operator+=(const SolveCounts& o) {
        lines += o.lines;
        static_hits += o.static_hits;
        dynamic_hits += o.dynamic_hits;
        motion_volume_lines += o.motion_volume_lines;
        overflow_lines += o.overflow_lines;
        sends += o.sends;
        first_shot_rays += o.first_shot_rays;
        lost_sends += o.lost_sends;
        iterations += o.iterations;
        return *this;
    }
};

// The bundle side a solve of ps with opt uses: opt.bundle_side, or for 0 the default
// (bundle_side_for: cells about a patch wide).
std::uint32_t bundle_side_of(const SolveOptions& opt, const PatchScene& ps);

struct Solution {
    FrameRange frames;
    // per frame of the range (0-based), its state (PatchScene::states); empty: every frame its own
    std::vector<std::uint32_t> frame_state;
    std::size_t patches = 0;
    std::uint64_t lines = 0, seed = 0;
    std::vector<float> radiosity;  // [state][patch][rgb], exitance B (W/m^2), emission included
    std::vector<float> standard_error;  // same layout; empty with one chain
    int error_batches = 1;  // chains behind radiosity (a chain part: its own)
    // a chain part (SolveOptions::first_chain, last_chain): its first chain, the chains of the
    // whole solve, and each of its chains' radiosity, [chain of the part][state][patch][rgb]
    // (empty when every chain was solved, or one: the mean is the answer)
    std::uint64_t first_chain = 0, chains_total = 1;
    std::vector<float> chain_radiosity;
    bool chain_part() const { return std::uint64_t(error_batches) < chains_total; }
    StageTimes times;
    SolveCounts counts;
    std::size_t counter_bytes = 0;
    std::size_t state_of(int frame) const {
        return frame_state.empty() ? std::size_t(frame) : std::size_t(frame_state[std::size_t(frame)]);
    }
    // B of frame index `frame` (0-based in the range)
    float radiosity_at(int frame, std::size_t patch, int c) const {
        return radiosity[(state_of(frame) * patches + patch) * 3 + std::size_t(c)];
    }
    // frame index `frame`'s [patch][rgb]
    const float* frame_radiosity(int frame) const { return radiosity.data() + state_of(frame) * patches * 3; }
};

// Where a solve stands at a boundary: enough to finish it with the very numbers an uninterrupted
// solve gives.
struct SolverCheckpoint {
    int pass = 0;                  // group of frames being solved
    std::uint64_t chain = 0;       // chain of lines within the pass
    std::uint64_t next_line = 0;   // first line index not yet transferred
    bool in_chain = false;         // the chain has begun: its counters are below
    MultipathCounters::State counters;
    // the pass's finished chains' radiosity sums, [frame of the pass][patch][rgb] (empty: none yet)
    std::vector<double> sum, sumsq;
    // the earlier passes' answers and standard errors, as Solution lays them out (empty in the first pass)
    std::vector<float> finished, finished_error;
    // a chain part: its chains' radiosity so far (Solution::chain_radiosity)
    std::vector<float> chain_radiosity;
    SolveCounts counts;
    StageTimes times;
};

Solution solve(ClContext& cl, const PatchScene& ps, const SolveOptions& opt);

// The knee k_c of the cost per frame (paper, "Implementation and usability"): quick solves with
// few lines over 1, 2, 4, ... frames; the smallest group whose time per frame is within 15% of the
// largest group's. At most ps.state_count(), and at most `most` frames (the memory plan's; 0: no cap).
int estimate_group_knee(ClContext& cl, const PatchScene& ps, const SolveOptions& opt, int most = 0);

}  // namespace mflm
