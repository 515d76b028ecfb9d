// line_plan.cpp — the pass plan: chains, line space, bank period, batch sizes, threads.
#include "engine/line_plan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/line_batch.h"
#include "engine/multipath_transfer.h"
#include "util/cpus.h"
#include "util/error.h"

namespace mflm {
namespace {

// A chain's least lines (chain_count): at 500 lines a chain, a closed room lost 13% to the power
// left unshot. The flush (SolveOptions::flush) removes that bias from long chains, not from
// short ones: their few flush lines leave many patches uncrossed, holding their unshot power.
constexpr std::uint64_t kMinChainLines = 125000;
// lines x frames of one batch at most: a batch's per-frame hits grow with both
constexpr std::uint64_t kLineFramesPerBatch = std::uint64_t(1) << 22;
// Frames a transfer thread owns at least: threads own disjoint frames of every patch's counters,
// so they share the cache lines where their frames meet, which below this many frames each costs
// more than the second thread gains (docs/benchmarks.md). An explicit thread count is obeyed.
constexpr int kFramesPerTransferThread = 24;

// Lines between banks of the float accumulators (MultipathCounters::bank_accumulated): the
// scene's largest patch takes about kBankAdditions crossings in that many lines. A line meeting
// the box crosses a flat patch of area A with probability 2A/S (Cauchy); `share` is the share of
// line indices that meet the box (bundles). Banking touches every counter, so a fixed short
// period would cost the transfer dearly where patches are crossed rarely.
std::uint64_t bank_period(const PatchScene& ps, double share) {
    float a_max = 0.0f;
    for (float a : ps.area) a_max = std::max(a_max, a);
    for (float a : ps.deformed.area) a_max = std::max(a_max, a);  // (a deforming patch at any frame)
    const double per_line = 2.0 * double(a_max) / ps.box_area() * share;
    if (!(per_line > 0.0)) return std::uint64_t(1) << 24;
    const double lines = double(MultipathCounters::kBankAdditions) / per_line;
    return static_cast<std::uint64_t>(
        std::clamp(lines, double(MultipathCounters::kBankAdditions), double(1 << 24)));
}

}  // namespace

std::uint64_t chain_count(const SolveOptions& opt) {
    return std::max<std::uint64_t>(
        1, std::min<std::uint64_t>(std::uint64_t(opt.error_batches), opt.lines / kMinChainLines));
}

SolvedChains solved_chains(const SolveOptions& opt) {
    SolvedChains c;
    c.first = opt.first_chain;
    c.total = chain_count(opt);
    if (opt.first_chain < c.total && opt.last_chain >= opt.first_chain)
        c.solved = std::min(opt.last_chain, c.total - 1) + 1 - opt.first_chain;
    return c;
}

LineSpace line_space(const PatchScene& ps, const SolveOptions& opt) {
    LineSpace ls;
    ls.size = opt.lines;
    if (opt.lines_from == LineSource::Sphere) return ls;
    MFLM_CHECK(opt.bundle_side != 1 && opt.bundle_side <= 4096, "bundle_side " << opt.bundle_side);
    ls.bundle_side = bundle_side_of(opt, ps);
    ls.share = bundle_line_share(ps);
    const double slots = std::ceil(double(opt.lines) / ls.share);
    if (!(slots < 1e18))
        throw InputError(std::to_string(opt.lines) + " lines are too many for bundles (1e18 grid cells at most)");
    ls.size = static_cast<std::uint64_t>(slots);
    return ls;
}

ChainSpan PassPlan::chain(std::uint64_t c, double flush) const {
    const std::uint64_t N = space.size, M = chains;
    ChainSpan s;
    s.first_line = N * c / M;
    s.lines = N * (c + 1) / M - s.first_line;
    s.first_ray = shots_total * c / M;
    s.shots = shots_total * (c + 1) / M - s.first_ray;
    const std::uint64_t inject = s.lines - static_cast<std::uint64_t>(double(s.lines) * flush);
    s.flush_from = s.first_line + inject;
    s.per_crossing = box_area / (2.0 * double(inject) * space.share);  // N: lines meeting the box
    return s;
}

int transfer_threads(int asked, int n_frames) {
    const int t = asked > 0 ? asked : std::clamp(n_frames / kFramesPerTransferThread, 1, usable_cpus());
    return std::max(1, std::min(t, n_frames));
}

PassPlan plan_pass(const PatchScene& ps, const SolveOptions& opt, int n_frames) {
    PassPlan plan;
    plan.space = line_space(ps, opt);
    plan.chains = chain_count(opt);
    // punctual lights reach the scene through the first shot alone: with none asked for, they
    // get as many rays as there are lines
    const double shot = opt.first_shot > 0.0 || ps.lights.empty() ? opt.first_shot : 1.0;
    plan.shots_total = static_cast<std::uint64_t>(std::ceil(shot * double(opt.lines)));
    plan.bank_every = bank_period(ps, plan.space.share);
    plan.box_area = ps.box_area();
    plan.threads = transfer_threads(opt.threads, n_frames);
    // many frames take smaller batches, so memory stays bounded (the result does not depend on
    // the batch size). Bundles: whole bundles, as many as the static kernel's packets want
    plan.ray_batch = static_cast<std::uint32_t>(std::min<std::uint64_t>(
        opt.batch, std::max<std::uint64_t>(1024, kLineFramesPerBatch / std::uint64_t(n_frames))));
    plan.line_batch = plan.ray_batch;
    if (plan.space.bundle_side > 0) {
        const std::uint64_t per = std::clamp<std::uint64_t>(
            kLineFramesPerBatch / std::uint64_t(n_frames) / plan.space.cells(), 1,
            bundles_per_batch(plan.space.bundle_side));
        plan.line_batch = static_cast<std::uint32_t>(std::min<std::uint64_t>(per * plan.space.cells(), 1u << 30));
    }
    return plan;
}

}  // namespace mflm
