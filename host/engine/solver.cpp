// solver.cpp — the solve: a pass over each group of frames; in a pass, chains of global lines,
// each shot first from the emitters, its batches of lines transferred frame by frame (Jacobi:
// then further bounces over the same lines), its last receivers drawn, its radiosity summed.
#include "engine/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <optional>
#include <system_error>

#include "engine/batch_pipeline.h"
#include "engine/chain_sums.h"
#include "engine/first_shot.h"
#include "engine/line_plan.h"
#include "engine/memory_plan.h"
#include "engine/multipath_transfer.h"
#include "engine/patch_rays.h"
#include "util/clock.h"
#include "util/cpus.h"
#include "util/error.h"
#include "util/memory.h"

namespace mflm {
namespace {

// One pass over frames [frame_offset, frame_offset + n_frames) of the solve (the range's frames,
// or its distinct states): the lines are split into independent chains (disjoint line and ray
// indices, counters of their own); each chain's radiosity is added to the pass's sums, which
// become the pass's answers when it ends. Everything a resumed pass needs to give the very numbers of
// an uninterrupted one is in the plan (made from the scene and options alone), the checkpoint
// (counters, sums, counts) and the chain being solved.
class PassSolver {
public:
    // `tables`, when valid, is still making the solution's tables and `sums`: waited for before
    // either is first read or written.
    PassSolver(ClContext& cl, const PatchScene& ps, const SolveOptions& opt, int pass, int passes,
               int frame_offset, int n_frames, Solution& sol, ChainSums& sums, std::future<void> tables = {})
        : ps_(ps), opt_(opt), pass_(pass), passes_(passes), frame_offset_(frame_offset),
          n_frames_(n_frames), sol_(sol), sums_(sums), tables_(std::move(tables)), plan_(plan_pass(ps, opt, n_frames)),
          jacobi_(opt.transfer == TransferRule::Jacobi),
          shot_emitters_(opt.first_shot > 0.0 ? first_shot_emitters(ps)
                                              : std::vector<std::uint8_t>(ps.patch_count(), 0)),
          roles_(patch_roles(ps)), pool_members_(pool_sizes(ps)),
          batcher_(cl, ps, opt.seed, frame_offset, n_frames, plan_.space.bundle_side) {
        static_patches_.resize(ps.patch_count());
        for (std::size_t p = 0; p < ps.patch_count(); ++p) static_patches_[p] = ps.group[p] < 0;
        const SolvedChains solved = solved_chains(opt);  // (solve refused a part past the end)
        first_chain_ = solved.first;
        end_chain_ = solved.first + solved.solved;
        // progress counts first-shot rays and global lines alike, over every pass (a chain part:
        // its chains')
        const ChainSpan first = plan_.chain(first_chain_, 0.0), last = plan_.chain(end_chain_ - 1, 0.0);
        work_start_ = first.first_ray + first.first_line;
        const std::uint64_t per_pass = last.first_ray + last.shots + last.end() - work_start_;
        work_before_ = std::uint64_t(pass) * per_pass;
        work_total_ = std::uint64_t(passes) * per_pass;
    }

    // Every chain of the pass from `resume` (null: the start) on.
    // The pass's answers are finished into the solution, its sums then dropped.
    void run(const SolverCheckpoint* resume) {
        for (std::uint64_t chain = resume ? resume->chain : first_chain_; chain < end_chain_; ++chain) {
            run_chain(chain, resume);
            resume = nullptr;
        }
        const std::size_t at = std::size_t(frame_offset_) * ps_.patch_count() * 3;
        wait_tables();
        sums_.finish_into(double(end_chain_ - first_chain_), sol_.radiosity.data() + at,
                          sol_.standard_error.empty() ? nullptr : sol_.standard_error.data() + at, plan_.threads);
        sums_ = ChainSums();
        std::uint64_t lines = 0;  // (the part's chains')
        for (std::uint64_t c = first_chain_; c < end_chain_; ++c) lines += plan_.chain(c, 0.0).lines;
        sol_.counts.lines += static_cast<std::uint64_t>(std::llround(double(lines) * plan_.space.share));
        if (pass_ + 1 < passes_ && opt_.at_boundary)  // the next pass starts afresh
            opt_.at_boundary([&] {
                SolverCheckpoint cp = snapshot(first_chain_, 0, nullptr);
                cp.pass = pass_ + 1;  // (no sums yet; this pass's answers among the finished)
                cp.finished = sol_.radiosity;
                cp.finished_error = sol_.standard_error;
                return cp;
            });
    }

private:
    void run_chain(std::uint64_t chain, const SolverCheckpoint* resume) {
        const ChainSpan span = plan_.chain(chain, jacobi_ ? 0.0 : opt_.flush);
        const bool resumed = resume && resume->in_chain && chain == resume->chain;
        const std::uint64_t start_line = resumed ? resume->next_line : span.first_line;
        // progress: the earlier chains' rays and lines, and what a resumed chain had done
        work_done_ = span.first_ray + span.first_line - work_start_ +
                     (resumed ? span.shots + (start_line - span.first_line) : 0);
        MultipathCounters& counters = start_counters(span);
        if (resumed) {
            if (jacobi_ || start_line < span.first_line || start_line > span.end())
                throw InputError("the checkpoint does not fit this solve (line " +
                                 std::to_string(start_line) + " is outside its chain)");
            counters.restore(resume->counters);
        }
        std::vector<float> power_to_crossing(ps_.patch_count());  // power -> per crossing, S / (2 N A_p)
        for (std::size_t p = 0; p < ps_.patch_count(); ++p)
            power_to_crossing[p] = static_cast<float>(span.per_crossing / double(ps_.area[p]));
        if (span.shots > 0 && !resumed) shoot_first(span, counters, power_to_crossing);
        std::vector<LineBatch> stored;  // Jacobi: the chain's lines, for every further bounce
        transfer_lines(chain, span, start_line, counters, jacobi_ ? &stored : nullptr);
        sol_.counter_bytes = std::max(sol_.counter_bytes, counters.bytes());
        if (jacobi_) further_bounces(stored, power_to_crossing, counters);
        else receive_chain_end(chain, counters);
        counters.close_chain(plan_.threads);
        wait_tables();
        sums_.add_chain(ps_, pool_members_, counters, frame_offset_, kept_chain(chain), plan_.threads);  // (the pass's frames)
        if (chain + 1 < end_chain_ && opt_.at_boundary)
            opt_.at_boundary([&] { return snapshot(chain + 1, span.end(), nullptr); });
    }

    // Where a chain part keeps this chain's radiosity over the pass's frames (null: not a part).
    float* kept_chain(std::uint64_t chain) const {
        if (sol_.chain_radiosity.empty()) return nullptr;
        const std::size_t per_frame = ps_.patch_count() * 3;
        return sol_.chain_radiosity.data() +
               (std::size_t(chain - first_chain_) * std::size_t(ps_.state_count()) + std::size_t(frame_offset_)) *
                   per_frame;
    }

    // The chain's counters: every patch's exit power per crossing (emitters shot first carry
    // none on the global lines) and reflectance, frame by frame for animated materials; one set
    // of counters restarted chain after chain.
    MultipathCounters& start_counters(const ChainSpan& span) {
        const std::size_t P = ps_.patch_count();
        std::vector<float> exit(3 * P), rho(3 * P);
        for (std::size_t p = 0; p < P; ++p)
            for (int c = 0; c < 3; ++c) {
                exit[3 * p + std::size_t(c)] = exit_of(ps_.emission[p][c], p, span);
                rho[3 * p + std::size_t(c)] = ps_.reflectance[p][c];
            }
        FrameVarying varying = frame_materials(span, counters_.has_value());
        if (counters_) counters_->restart(std::move(exit), std::move(varying.exit));
        else counters_.emplace(P, n_frames_, std::move(exit), std::move(rho), std::move(varying));
        counters_->set_rule(opt_.transfer);
        return *counters_;
    }

    float exit_of(float emission, std::size_t p, const ChainSpan& span) const {
        return shot_emitters_[p] ? 0.0f : static_cast<float>(double(emission) * span.per_crossing);
    }

    // The patches of animated materials and deforming meshes over the pass's frames
    // (MultipathCounters' FrameVarying): a row each, in patch order. exit_only: the next chain's
    // exit alone (the counters keep the rest, the same for every chain of the pass).
    FrameVarying frame_materials(const ChainSpan& span, bool exit_only) const {
        FrameVarying out;
        if (ps_.material_frames.rows() == 0 && ps_.deformed.rows() == 0) return out;
        const std::size_t P = ps_.patch_count(), F = std::size_t(n_frames_);
        out.row.assign(P, -1);
        std::int32_t rows = 0;
        for (std::size_t p = 0; p < P; ++p)
            if (ps_.material_frames.row_of(p) >= 0 || ps_.deformed.row_of(p) >= 0) out.row[p] = rows++;
        out.exit.resize(std::size_t(rows) * F * 3);
        if (!exit_only) {
            out.reflectance.resize(out.exit.size());
            out.crossing_scale.resize(std::size_t(rows) * F);
        }
        for (std::size_t p = 0; p < P; ++p) {
            if (out.row[p] < 0) continue;
            const std::size_t r = std::size_t(out.row[p]);
            for (std::size_t f = 0; f < F; ++f) {
                const int frame = frame_offset_ + int(f);
                const glm::vec3 e = ps_.emission_at(p, frame);
                for (int c = 0; c < 3; ++c) out.exit[(r * F + f) * 3 + std::size_t(c)] = exit_of(e[c], p, span);
                if (exit_only) continue;
                const glm::vec3 rho = ps_.reflectance_at(p, frame);
                for (int c = 0; c < 3; ++c) out.reflectance[(r * F + f) * 3 + std::size_t(c)] = rho[c];
                // (a patch without area at this frame -- a part scaled to nothing -- takes none)
                const float a = ps_.area_at(p, frame);
                out.crossing_scale[r * F + f] = a > 0.0f && std::isfinite(ps_.area[p] / a) ? ps_.area[p] / a : 0.0f;
            }
        }
        return out;
    }

    void shoot_first(const ChainSpan& span, MultipathCounters& counters,
                     const std::vector<float>& power_to_crossing) {
        const auto progress = [&](std::uint64_t done) { report(work_done_ + done); };
        const FirstShotCounts fs = first_shot(ps_, batcher_, opt_.seed, span.first_ray, span.shots,
                                              double(span.inject()) * plan_.space.share, shot_emitters_, roles_,
                                              counters, frame_offset_, plan_.ray_batch, sol_.times, progress);
        if (pass_ == 0) sol_.counts.first_shot_rays += fs.rays;
        work_done_ += span.shots;
        if (jacobi_) counters.next_iteration(power_to_crossing, false);  // bank the first shot
    }

    // Lines [start_line, span.end()) through the counters; each batch kept in `store` (Jacobi)
    // or followed by a boundary where the solve may stop (multi-path).
    void transfer_lines(std::uint64_t chain, const ChainSpan& span, std::uint64_t start_line,
                        MultipathCounters& counters, std::vector<LineBatch>* store) {
        BatchPipeline batches(batcher_, roles_, start_line, span.end(), plan_.line_batch);
        while (!batches.done()) {
            LineBatch& b = batches.next(sol_.times);
            sol_.counts += b.counts;
            const auto t0 = std::chrono::steady_clock::now();
            // the lines before the flush inject emission, those from it on do not
            const std::uint32_t inject = b.first >= span.flush_from
                ? 0u : static_cast<std::uint32_t>(std::min<std::uint64_t>(b.hits.n, span.flush_from - b.first));
            if (inject > 0)
                sol_.counts.sends += transfer_batch(b, plan_.bank_every, roles_, counters, n_frames_, plan_.threads, 0, inject);
            if (inject < b.hits.n) {
                counters.stop_emission();  // (idempotent)
                sol_.counts.sends += transfer_batch(b, plan_.bank_every, roles_, counters, n_frames_, plan_.threads,
                                                    inject, b.hits.n);
            }
            sol_.times.transfer += seconds_since(t0);
            const std::uint64_t next = b.first + b.hits.n;
            work_done_ += b.hits.n;
            report(work_done_);
            if (store) store->push_back(std::move(b));
            else if (opt_.at_boundary && next < span.end())
                opt_.at_boundary([&] { return snapshot(chain, next, &counters); });
        }
    }

    // Jacobi: bounce after bounce over the stored lines, until one carries under 1e-5 of the first.
    void further_bounces(const std::vector<LineBatch>& stored, const std::vector<float>& power_to_crossing,
                         MultipathCounters& counters) {
        double first_bounce = -1.0;
        for (int it = 1; it < opt_.max_iterations; ++it) {
            const double received = counters.next_iteration(power_to_crossing);
            if (first_bounce < 0.0) first_bounce = received;
            if (!(received > 1e-5 * first_bounce)) break;
            const auto t0 = std::chrono::steady_clock::now();
            for (const LineBatch& b : stored)
                sol_.counts.sends += transfer_batch(b, plan_.bank_every, roles_, counters, n_frames_, plan_.threads);
            sol_.times.transfer += seconds_since(t0);
            ++sol_.counts.iterations;
        }
    }

    // Multi-path: fair receivers for the static patches crossed once (patch_rays.h).
    void receive_chain_end(std::uint64_t chain, MultipathCounters& counters) {
        const std::vector<std::uint32_t> once = counters.needing_receivers(static_patches_);
        if (once.empty()) return;
        counters.give_receivers(once, draw_receivers(ps_, roles_, batcher_, opt_.seed, chain << 32, once,
                                                     n_frames_, plan_.ray_batch, sol_.times));
    }

    // The state at a boundary, for checkpoints.
    SolverCheckpoint snapshot(std::uint64_t chain, std::uint64_t next_line, const MultipathCounters* c) {
        wait_tables();
        SolverCheckpoint cp;
        cp.pass = pass_;
        cp.chain = chain;
        cp.next_line = next_line;
        cp.in_chain = c != nullptr;
        if (c) cp.counters = c->state();
        cp.sum = sums_.sum;
        cp.sumsq = sums_.sumsq;
        if (pass_ > 0) {  // the earlier passes' answers
            cp.finished = sol_.radiosity;
            cp.finished_error = sol_.standard_error;
        }
        cp.chain_radiosity = sol_.chain_radiosity;
        cp.counts = sol_.counts;
        cp.times = sol_.times;
        return cp;
    }

    void wait_tables() {
        if (tables_.valid()) tables_.get();  // (rethrows what the helper threw: no memory)
    }

    void report(std::uint64_t done) const {
        if (opt_.progress) opt_.progress(double(work_before_ + done) / double(work_total_));
    }

    const PatchScene& ps_;
    const SolveOptions& opt_;
    const int pass_, passes_, frame_offset_, n_frames_;
    Solution& sol_;
    ChainSums& sums_;
    std::future<void> tables_;
    const PassPlan plan_;
    const bool jacobi_;
    const std::vector<std::uint8_t> shot_emitters_;
    const PatchRoles roles_;
    const std::vector<std::uint32_t> pool_members_;
    std::vector<std::uint8_t> static_patches_;
    LineBatcher batcher_;
    std::optional<MultipathCounters> counters_;
    std::uint64_t first_chain_ = 0, end_chain_ = 1;  // the chains solved (a part: some)
    std::uint64_t work_start_ = 0, work_before_ = 0, work_total_ = 1, work_done_ = 0;
};

// The solve's own tables against the limit (the caller planned the group with what the process
// already holds: run_solve_job): refuse, saying what to change, a group that cannot fit.
void check_memory(const PatchScene& ps, const SolveOptions& opt, int group) {
    const std::uint64_t limit = opt.memory_limit > 0 ? opt.memory_limit : default_memory_limit_bytes();
    if (limit == 0) return;
    const MemoryPlan plan = plan_memory(ps, opt, limit, 0, table_copies(bool(opt.at_boundary), opt.resume != nullptr));
    refuse_unless_one_frame_fits(plan, ps.patch_count());
    if (group > plan.group)
        throw InputError("solving " + std::to_string(ps.patch_count()) + " patches x " + std::to_string(group) +
                         " frames together needs about " + gigabytes(plan.need(group)) + ", over the " +
                         gigabytes(limit) + " limit: solve at most " + std::to_string(plan.group) +
                         " frames together (--group), or raise --memory-limit");
}

}  // namespace

std::uint32_t bundle_side_of(const SolveOptions& opt, const PatchScene& ps) {
    return opt.bundle_side > 0 ? opt.bundle_side : bundle_side_for(ps.radius, ps.patch_size);
}

Solution solve(ClContext& cl, const PatchScene& ps, const SolveOptions& opt) {
    MFLM_CHECK(opt.lines >= 1 && opt.batch >= 1, "lines " << opt.lines << ", batch " << opt.batch);
    MFLM_CHECK(opt.error_batches >= 1 && opt.error_batches <= 1024, "error_batches " << opt.error_batches);
    MFLM_CHECK(opt.first_shot >= 0.0 && opt.first_shot <= 100.0, "first_shot " << opt.first_shot);
    MFLM_CHECK(opt.flush >= 0.0 && opt.flush < 1.0, "flush " << opt.flush);
    MFLM_CHECK(opt.group >= 0, "group " << opt.group);
    Solution sol;
    sol.frames = ps.frames;
    sol.frame_state = ps.states.of_frame;
    sol.patches = ps.patch_count();
    sol.lines = opt.lines;
    sol.seed = opt.seed;
    const int k = ps.state_count();
    const std::size_t n = std::size_t(k) * sol.patches * 3;
    const int group = requested_group(ps, opt);
    const int passes = (k + group - 1) / group;
    check_memory(ps, opt, group);
    const SolvedChains span = solved_chains(opt);
    const std::uint64_t chains = span.total;
    if (span.solved == 0)
        throw InputError("--chains " + std::to_string(opt.first_chain) + "-" +
                         (opt.last_chain == ~std::uint64_t(0) ? std::string("") : std::to_string(opt.last_chain)) +
                         ": this solve's lines make " + std::to_string(chains) + " chains, 0-" +
                         std::to_string(chains - 1) + " (at most --error-batches, each of at least 125k lines)");
    const std::uint64_t solved = span.solved, end_chain = opt.first_chain + solved;
    sol.first_chain = opt.first_chain;
    sol.chains_total = chains;
    const SolverCheckpoint* resume = opt.resume;
    const std::size_t per_frame = sol.patches * 3;
    // The answers' tables and the first pass's sums: each page of them faulted in as it is first
    // written (150 MB on the 60-frame test-1 room). A fresh solve with a core to spare makes them
    // on a helper thread while its first pass starts, and the pass waits for them before it
    // first uses them; otherwise (a resumed solve: to read the checkpoint into) the tables are
    // made here and each pass makes its own sums.
    ChainSums first_sums;
    auto make_tables = [&sol, n, solved, chains] {
        sol.radiosity.assign(n, 0.0f);  // filled pass by pass; each pass's sums live only through it
        if (solved > 1) sol.standard_error.assign(n, 0.0f);
        // (a part of one chain needs none: its answer is that chain's radiosity to the bit)
        if (solved > 1 && solved < chains) sol.chain_radiosity.assign(std::size_t(solved) * n, 0.0f);
    };
    std::future<void> tables;
    if (!resume && opt.threads != 1 && usable_cpus() > 1) {
        try {
            tables = std::async(std::launch::async, [&, first_n = std::size_t(std::min(group, k)) * per_frame] {
                make_tables();
                first_sums = ChainSums(first_n);
            });
        } catch (const std::system_error&) {  // no thread to be had: here, then
        }
    }
    if (!tables.valid()) make_tables();
    if (resume) {
        const int first = resume->pass * group;
        const std::size_t pass_n = resume->pass >= 0 && resume->pass < passes
                                       ? std::size_t(std::min(group, k - first)) * per_frame : 0;
        if (resume->pass < 0 || resume->pass >= passes || resume->chain >= end_chain || resume->chain < opt.first_chain ||
            resume->chain_radiosity.size() != sol.chain_radiosity.size() ||
            (!resume->sum.empty() && resume->sum.size() != pass_n) || resume->sumsq.size() != resume->sum.size() ||
            (resume->sum.empty() && (resume->chain > opt.first_chain || resume->in_chain)) ||
            (resume->pass > 0 && resume->finished.size() != n) ||
            (resume->pass > 0 && resume->finished_error.size() != sol.standard_error.size()))
            throw InputError("the checkpoint does not fit this solve");
        if (resume->pass > 0) {
            sol.radiosity = resume->finished;
            sol.standard_error = resume->finished_error;
        }
        if (!sol.chain_radiosity.empty()) sol.chain_radiosity = resume->chain_radiosity;
        sol.counts = resume->counts;
        sol.times = resume->times;
    }
    for (int g = resume ? resume->pass : 0; g < passes; ++g) {
        const int first = g * group, frames = std::min(group, k - first);
        const bool resumed = resume && resume->pass == g;
        const bool made = tables.valid();  // (a fresh solve's first pass: its sums on the helper)
        ChainSums own(made ? 0 : std::size_t(frames) * per_frame);
        if (resumed && !resume->sum.empty()) {
            own.sum = resume->sum;
            own.sumsq = resume->sumsq;
        }
        PassSolver(cl, ps, opt, g, passes, first, frames, sol, made ? first_sums : own, std::move(tables))
            .run(resumed ? resume : nullptr);
    }
    if (tables.valid()) tables.get();  // (no pass took it)
    sol.error_batches = static_cast<int>(solved);
    return sol;
}

namespace {

// The first n frames (states) of ps, for the knee's quick solves.
PatchScene first_frames(const PatchScene& ps, int n) {
    PatchScene part = ps;
    if (part.states.first_frame.empty()) part.frames.last = part.frames.first + n - 1;
    else part.states.first_frame.resize(std::size_t(n));  // (the solve reads no more of the table)
    for (auto& mg : part.groups) {  // the group's per-frame tables, first n frames
        if (mg.tables >= 0) continue;  // (none of its own)
        mg.forward.resize(std::size_t(n));
        mg.inverse.resize(std::size_t(n));
        mg.frame_boxes.resize(std::size_t(n) * 6);
    }
    part.material_frames.reflectance.resize(std::size_t(n) * part.material_frames.rows());
    part.material_frames.emission.resize(part.material_frames.reflectance.size());
    part.deformed.corners.resize(std::size_t(n) * part.deformed.rows() * 3);
    part.deformed.area.resize(std::size_t(n) * part.deformed.rows());
    return part;
}

}  // namespace

int estimate_group_knee(ClContext& cl, const PatchScene& ps, const SolveOptions& opt, int most) {
    const int k = most > 0 ? std::min(most, ps.state_count()) : ps.state_count();
    SolveOptions quick = opt;
    quick.lines = std::max<std::uint64_t>(2000, std::min<std::uint64_t>(20000, opt.lines / 20));
    quick.error_batches = 1;
    quick.first_chain = 0;
    quick.last_chain = ~std::uint64_t(0);
    quick.group = 0;
    quick.independent = false;
    quick.progress = nullptr;
    quick.at_boundary = nullptr;
    std::vector<std::pair<int, double>> per_frame;
    // warm-up: kernel builds and first launches are not part of any group's cost
    solve(cl, first_frames(ps, std::min(k, 2)), quick);
    for (int g = 1;; g *= 2) {
        const int n = std::min(g, k);
        const PatchScene part = first_frames(ps, n);
        auto t0 = std::chrono::steady_clock::now();
        solve(cl, part, quick);
        per_frame.emplace_back(n, seconds_since(t0) / n);
        if (n == k) break;
    }
    const double floor = per_frame.back().second;
    for (const auto& [n, t] : per_frame)
        if (t <= 1.15 * floor) return n;
    return k;
}

}  // namespace mflm
