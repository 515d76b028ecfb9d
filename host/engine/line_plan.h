// line_plan.h — how one pass's lines are laid out before any is cast: the line space (sphere
// lines or bundle grid cells), the independent chains it is cut into, each chain's emission and
// flush windows, the bank period of the float counters, batch sizes and transfer threads.
// Everything here depends on the scene and the options only, never on the machine's timing, so a
// resumed solve makes the very same plan.
#pragma once
#include <cstdint>

#include "engine/patch_scene.h"
#include "engine/solver.h"

namespace mflm {

// Independent chains of lines: at most opt.error_batches, each of at least 125k lines (a chain
// ends with power still unshot, a bias that grows as its lines shrink, so short solves stay one
// chain and report no error estimate).
std::uint64_t chain_count(const SolveOptions& opt);
// The chains a solve of opt solves: opt.first_chain on to its last_chain or the last of the
// chain_count(opt) (`solved` of them; none when first_chain is past the end, which solve refuses)
struct SolvedChains {
    std::uint64_t first = 0, solved = 0, total = 1;
};
SolvedChains solved_chains(const SolveOptions& opt);

// The line space of a solve: indices 0 .. size - 1, each a line (sphere) or a grid cell of a
// bundle; `share` is the expected fraction of indices whose line meets the box, so that size x
// share lines of the sphere construction have the same density. (Bundles: a chain may begin
// inside a bundle, whose direction two chains then share -- one of dozens in each.)
struct LineSpace {
    std::uint32_t bundle_side = 0;  // 0: lines through the sphere
    std::uint64_t size = 0;
    double share = 1.0;
    std::uint64_t cells() const { return std::uint64_t(bundle_side) * bundle_side; }
};
LineSpace line_space(const PatchScene& ps, const SolveOptions& opt);

// One chain's share of the line space and of the first-shot rays.
struct ChainSpan {
    std::uint64_t first_line = 0, lines = 0;  // line indices [first_line, end())
    std::uint64_t first_ray = 0, shots = 0;   // first-shot rays
    // the last lines carry no new emission: they flush the power still unshot (multi-path rule),
    // so little is left at the chain's end; the lines before inject all of it
    std::uint64_t flush_from = 0;
    double per_crossing = 0.0;  // emitted power a crossing carries per unit of E: S / (2 N_inject)
    std::uint64_t end() const { return first_line + lines; }
    std::uint64_t inject() const { return flush_from - first_line; }
};

// The plan of one pass over n_frames frames.
struct PassPlan {
    LineSpace space;
    std::uint64_t chains = 1;
    std::uint64_t shots_total = 0;  // first-shot rays of the pass, all chains
    std::uint64_t bank_every = 1;   // lines between banks of the float accumulators
    int threads = 1;                // transfer threads, each owning a slice of the frames
    std::uint32_t ray_batch = 1;    // first-shot rays (and receiver rays) per launch
    std::uint32_t line_batch = 1;   // line indices per launch (bundles: whole bundles)
    double box_area = 0.0;          // S, the scene box's surface
    // chain c of the pass, the last `flush` of its lines flushing (0 under Jacobi)
    ChainSpan chain(std::uint64_t c, double flush) const;
};
PassPlan plan_pass(const PatchScene& ps, const SolveOptions& opt, int n_frames);

// The transfer's threads for n_frames frames solved together: `asked` (--threads), else one per
// 24 frames up to the usable CPUs (util/cpus.h); never more than the frames.
int transfer_threads(int asked, int n_frames);

}  // namespace mflm
