// solver.cpp — batches of global lines through the kernels, per-frame visibility lists, and the
// global multi-path transfer; frames split across threads (each frame's counters are its own, so
// the result does not depend on the thread count).
#include "engine/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <optional>
#include <thread>

#include "engine/first_shot.h"
#include "engine/patch_rays.h"
#include "engine/multipath_transfer.h"
#include "util/clock.h"
#include "util/error.h"
#include "util/memory.h"

namespace mflm {
namespace {

// Independent chains, each of at least kMinChainLines lines: a chain ends with power still unshot
// (received, not yet sent on), a bias that grows as its lines shrink (at 500 lines a chain, a
// closed room lost 13%), so short solves stay one chain and report no error estimate. The flush
// (SolveOptions::flush) removes the bias of long chains, not of short ones: their few flush lines
// leave many patches uncrossed, holding their unshot power.
constexpr std::uint64_t kMinChainLines = 125000;
// lines x frames of one batch at most (see solve_pass)
constexpr std::uint64_t kLineFramesPerBatch = std::uint64_t(1) << 22;
std::uint64_t chain_count(const SolveOptions& opt) {
    return std::max<std::uint64_t>(
        1, std::min<std::uint64_t>(std::uint64_t(opt.error_batches), opt.lines / kMinChainLines));
}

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

LineSpace line_space(const PatchScene& ps, const SolveOptions& opt) {
    LineSpace ls;
    ls.size = opt.lines;
    if (opt.lines_from == LineSource::Sphere) return ls;
    if (opt.bundle_side == 1 || opt.bundle_side > 4096)
        throw UsageError("--bundle-side must be from 2 to 4096 (0: about a patch a cell)");
    ls.bundle_side = bundle_side_of(opt, ps);
    ls.share = bundle_line_share(ps);
    const double slots = std::ceil(double(opt.lines) / ls.share);
    if (!(slots < 1e18)) throw UsageError("--lines is too large for bundles");
    ls.size = static_cast<std::uint64_t>(slots);
    return ls;
}

// Lines between banks of the float accumulators (MultipathCounters::bank_accumulated): the
// scene's largest patch takes about kBankAdditions crossings in that many lines. A line meeting
// the box crosses a flat patch of area A with probability 2A/S (Cauchy); `share` is the share of
// line indices that meet the box (bundles). Banking touches every counter, so banking at a fixed
// 4096 lines cost 5% of a 30-frame solve where the largest patch took 4 crossings between banks.
std::uint64_t bank_period(const PatchScene& ps, double share) {
    float a_max = 0.0f;
    for (float a : ps.area) a_max = std::max(a_max, a);
    const double per_line = 2.0 * double(a_max) / ps.box_area() * share;
    if (!(per_line > 0.0)) return std::uint64_t(1) << 24;
    const double lines = double(MultipathCounters::kBankAdditions) / per_line;
    return static_cast<std::uint64_t>(
        std::clamp(lines, double(MultipathCounters::kBankAdditions), double(1 << 24)));
}

// frames a transfer thread should own at least (solve_pass)
constexpr int kFramesPerTransferThread = 24;

// lines ahead whose counters are fetched while a line is applied
constexpr std::uint32_t kPrefetchAhead = 2;

// Transfers the lines of one batch for frames [fa, fb) of the counters, banking every
// `bank_every` line indices.
void transfer_batch(std::uint64_t first_line, std::uint64_t bank_every, const BatchHits& bh,
                    const std::vector<std::uint32_t>& send_offsets,
                    const std::vector<Send>& static_sends, const PatchRoles& roles,
                    MultipathCounters& counters, int fa, int fb, std::uint64_t* n_sends) {
    std::vector<float> scratch;
    std::vector<MfHit> merged, frame_dyn;
    std::vector<Send> sends;
    std::uint64_t count = 0;
    // banked at fixed line indices (multiples of bank_every), so batch sizes and checkpoints
    // change no rounding
    std::uint64_t next_bank = (first_line + bank_every - 1) / bank_every * bank_every;
    for (std::uint32_t i = 0; i < bh.n; ++i) {
        if (first_line + i == next_bank) {
            counters.bank_accumulated(fa, fb);
            next_bank += bank_every;
        }
        const Send* ss = static_sends.data() + send_offsets[i];
        const std::size_t ns = send_offsets[i + 1] - send_offsets[i];
        if (i + kPrefetchAhead < bh.n) {
            const std::uint32_t a = send_offsets[i + kPrefetchAhead];
            counters.prefetch(static_sends.data() + a, send_offsets[i + kPrefetchAhead + 1] - a,
                              fa, fb);
        }
        const FrameHit* dyn = bh.dynamic_hits.data() + bh.dynamic_offsets[i];
        const FrameHit* dyn_end = bh.dynamic_hits.data() + bh.dynamic_offsets[i + 1];
        // frames with no dynamic hit on this line share the static visibility list
        while (dyn != dyn_end && int(dyn->frame) < fa) ++dyn;
        int f = fa;
        while (f < fb) {
            int next_dyn = (dyn != dyn_end) ? std::min(int(dyn->frame), fb) : fb;
            if (next_dyn > f) {
                counters.apply(ss, ns, f, next_dyn, scratch);
                count += ns * std::size_t(next_dyn - f);
                f = next_dyn;
                continue;
            }
            // frame f has dynamic hits: its own visibility list
            frame_dyn.clear();
            while (dyn != dyn_end && int(dyn->frame) == f) frame_dyn.push_back((dyn++)->hit);
            merge_lists(bh.static_hits.data() + bh.static_offsets[i],
                        bh.static_offsets[i + 1] - bh.static_offsets[i], frame_dyn.data(),
                        frame_dyn.size(), merged);
            sends.clear();
            append_sends(merged.data(), merged.size(), roles, sends);
            counters.apply(sends.data(), sends.size(), f, f + 1, scratch);
            count += sends.size();
            ++f;
        }
    }
    *n_sends = count;
}

// Transfers one batch with the frames split over `threads` threads; returns the sends applied.
std::uint64_t transfer_on_threads(std::uint64_t first_line, std::uint64_t bank_every,
                                  const BatchHits& bh,
                                  const std::vector<std::uint32_t>& offsets,
                                  const std::vector<Send>& static_sends, const PatchRoles& roles,
                                  MultipathCounters& counters, int n_frames, int threads) {
    std::vector<std::uint64_t> sends(std::size_t(threads), 0);
    if (threads == 1) {
        transfer_batch(first_line, bank_every, bh, offsets, static_sends, roles, counters, 0, n_frames,
                       &sends[0]);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t) {
            const int fa = n_frames * t / threads, fb = n_frames * (t + 1) / threads;
            pool.emplace_back(transfer_batch, first_line, bank_every, std::cref(bh), std::cref(offsets),
                              std::cref(static_sends), std::cref(roles), std::ref(counters), fa, fb,
                              &sends[std::size_t(t)]);
        }
        for (auto& th : pool) th.join();
    }
    std::uint64_t total = 0;
    for (auto v : sends) total += v;
    return total;
}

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

// One chain's radiosity at frame f, [patch][rgb]: B = E + accumulated / A, except that the
// pieces of a pool (PatchScene::pool; pool_members from pool_sizes) share their irradiance
// (accumulated / reflectance, over the pool's area), each reflecting it with its own reflectance.
void chain_radiosity(const PatchScene& ps, const std::vector<std::uint32_t>& pool_members,
                     const MultipathCounters& counters, int f, std::vector<double>& b,
                     std::vector<double>& incident, std::vector<double>& area) {
    const std::size_t P = ps.patch_count();
    b.resize(3 * P);
    for (std::size_t p = 0; p < P; ++p)
        for (int c = 0; c < 3; ++c)
            b[3 * p + std::size_t(c)] = double(ps.emission[p][c]) +
                                        double(counters.accumulated(p, f, c)) / double(ps.area[p]);
    if (pool_members.empty()) return;
    incident.assign(3 * P, 0.0);
    area.assign(3 * P, 0.0);
    for (std::size_t p = 0; p < P; ++p) {
        const std::size_t root = ps.pool[p];
        if (pool_members[root] < 2) continue;  // a patch not cut keeps its own estimate
        for (int c = 0; c < 3; ++c) {
            const double rho = ps.reflectance[p][c];
            if (!(rho > 0.0)) continue;
            incident[3 * root + std::size_t(c)] += double(counters.accumulated(p, f, c)) / rho;
            area[3 * root + std::size_t(c)] += double(ps.area[p]);
        }
    }
    for (std::size_t p = 0; p < P; ++p) {
        const std::size_t root = ps.pool[p];
        if (pool_members[root] < 2) continue;
        for (int c = 0; c < 3; ++c) {
            const double rho = ps.reflectance[p][c];
            const std::size_t at = 3 * root + std::size_t(c);
            if (rho > 0.0 && area[at] > 0.0)
                b[3 * p + std::size_t(c)] = double(ps.emission[p][c]) + rho * incident[at] / area[at];
        }
    }
}

// A finished chain's radiosity, every frame, added to the chains' sums of B and B^2.
void add_chain_radiosity(const PatchScene& ps, const std::vector<std::uint32_t>& pool_members,
                         const MultipathCounters& counters, int frame_offset,
                         std::vector<double>& sum, std::vector<double>& sumsq) {
    const std::size_t P = ps.patch_count();
    std::vector<double> b, incident, area;
    for (int f = 0; f < counters.frames(); ++f) {
        chain_radiosity(ps, pool_members, counters, f, b, incident, area);
        for (std::size_t i = 0; i < 3 * P; ++i) {
            const std::size_t at = std::size_t(frame_offset + f) * P * 3 + i;
            sum[at] += b[i];
            sumsq[at] += b[i] * b[i];
        }
    }
}

// One pass over frames [frame_offset, frame_offset + n_frames) of the range: the lines are split
// into opt.error_batches independent chains (disjoint line and ray indices, counters of their
// own); each chain's radiosity is summed into sum / sumsq, indexed [frame of the range][patch][rgb].
// `resume` (or null) is where to start within this pass.
void solve_pass(ClContext& cl, const PatchScene& ps, const SolveOptions& opt, int frame_offset,
                int n_frames, Solution& sol, int pass, int passes, std::vector<double>& sum,
                std::vector<double>& sumsq, const SolverCheckpoint* resume) {
    const std::size_t P = ps.patch_count();
    const std::uint64_t M = chain_count(opt);
    const LineSpace space = line_space(ps, opt);
    const std::uint64_t N = space.size;  // line indices (bundles: grid cells)
    const std::uint64_t bank_every = bank_period(ps, space.share);
    const std::uint64_t shots_total =
        static_cast<std::uint64_t>(std::ceil(opt.first_shot * double(opt.lines)));
    // progress counts first-shot rays and global lines alike, over every pass
    const std::uint64_t work_before = std::uint64_t(pass) * (shots_total + N);
    const std::uint64_t work_total = std::uint64_t(passes) * (shots_total + N);
    std::vector<std::uint8_t> shot_emitters =
        shots_total > 0 ? first_shot_emitters(ps) : std::vector<std::uint8_t>(P, 0);
    const PatchRoles roles = patch_roles(ps);
    std::vector<std::uint8_t> static_patches(P);
    for (std::size_t p = 0; p < P; ++p) static_patches[p] = ps.group[p] < 0;
    const std::vector<std::uint32_t> pool_members = pool_sizes(ps);
    LineBatcher batcher(cl, ps, opt.seed, frame_offset, n_frames, space.bundle_side);
    // Transfer threads own disjoint frames of every patch's counters, so they share the cache
    // lines where their frames meet: below kFramesPerTransferThread frames each, that sharing
    // costs more than the second thread gains (30 frames, 1M lines: 0.45 s on two threads,
    // 0.32 s on one; 2 frames: 0.09 s against 0.06 s). An explicit thread count is obeyed.
    int threads = opt.threads > 0
                      ? opt.threads
                      : std::clamp(n_frames / kFramesPerTransferThread, 1,
                                   std::max(1, int(std::thread::hardware_concurrency())));
    threads = std::min(threads, n_frames);
    // a batch's per-frame hits grow with lines x frames: many frames take smaller batches, so
    // memory stays bounded (the result does not depend on the batch size). Bundles: whole
    // bundles, as many as the static kernel's packets want (bundles_per_batch)
    const std::uint32_t batch = static_cast<std::uint32_t>(std::min<std::uint64_t>(
        opt.batch, std::max<std::uint64_t>(1024, kLineFramesPerBatch / std::uint64_t(n_frames))));
    std::uint32_t line_batch = batch;  // (first-shot rays go in batches of `batch`)
    if (space.bundle_side > 0) {
        const std::uint64_t per = std::clamp<std::uint64_t>(
            kLineFramesPerBatch / std::uint64_t(n_frames) / space.cells(), 1,
            bundles_per_batch(space.bundle_side));
        line_batch = static_cast<std::uint32_t>(std::min<std::uint64_t>(per * space.cells(), 1u << 30));
    }
    const bool jacobi = opt.transfer == TransferRule::Jacobi;
    std::uint64_t work_done = 0;
    BatchHits bh;
    std::vector<Send> static_sends;
    std::vector<std::uint32_t> send_offsets;
    // the state at a boundary, for checkpoints
    auto snapshot = [&](std::uint64_t chain, std::uint64_t next_line, const MultipathCounters* c) {
        SolverCheckpoint cp;
        cp.pass = pass;
        cp.chain = chain;
        cp.next_line = next_line;
        cp.in_chain = c != nullptr;
        if (c) cp.counters = c->state();
        cp.sum = sum;
        cp.sumsq = sumsq;
        cp.counts = sol.counts;
        cp.times = sol.times;
        return cp;
    };
    std::optional<MultipathCounters> chain_counters;  // one chain's, then restarted for the next
    for (std::uint64_t chain = resume ? resume->chain : 0; chain < M; ++chain) {
        const std::uint64_t first_line = N * chain / M, lines = N * (chain + 1) / M - first_line;
        const bool resumed = resume && resume->in_chain && chain == resume->chain;
        const std::uint64_t start_line = resumed ? resume->next_line : first_line;
        const std::uint64_t first_ray = shots_total * chain / M,
                            shots = shots_total * (chain + 1) / M - first_ray;
        // progress: the earlier chains' rays and lines, and what a resumed chain had done
        work_done = first_ray + first_line + (resumed ? shots + (start_line - first_line) : 0);
        // the chain's last lines carry no new emission: they flush the power still unshot, so
        // little is left at the chain's end; the lines before them inject all of it
        const std::uint64_t flush =
            jacobi ? 0 : static_cast<std::uint64_t>(double(lines) * opt.flush);
        const std::uint64_t inject = lines - flush;
        const std::uint64_t flush_from = first_line + inject;
        // E * S / (2N), N the lines meeting the box (bundles: in expectation)
        const double per_crossing = ps.box_area() / (2.0 * double(inject) * space.share);
        std::vector<float> exit(3 * P), rho(3 * P);
        for (std::size_t p = 0; p < P; ++p)
            for (int c = 0; c < 3; ++c) {
                // emitters shot first carry no exit power on the global lines
                exit[3 * p + std::size_t(c)] =
                    shot_emitters[p] ? 0.0f : static_cast<float>(double(ps.emission[p][c]) * per_crossing);
                rho[3 * p + std::size_t(c)] = ps.reflectance[p][c];
            }
        if (chain_counters) chain_counters->restart(std::move(exit));
        else chain_counters.emplace(P, n_frames, std::move(exit), std::move(rho));
        MultipathCounters& counters = *chain_counters;
        counters.set_rule(opt.transfer);
        if (resumed) {
            if (jacobi || start_line < first_line || start_line > first_line + lines)
                throw InputError("the checkpoint does not fit this solve (line " +
                                 std::to_string(start_line) + " is outside its chain)");
            counters.restore(resume->counters);
        } else if (resume && chain == resume->chain && !resume->counters.receivers.empty()) {
            counters.continue_receivers(resume->counters.receivers);  // saved between chains
        }
        std::vector<float> crossing_scale(P);  // power -> power per crossing, S / (2 N A_p)
        for (std::size_t p = 0; p < P; ++p)
            crossing_scale[p] = static_cast<float>(per_crossing / double(ps.area[p]));
        struct StoredBatch {
            BatchHits hits;
            std::vector<Send> sends;
            std::vector<std::uint32_t> offsets;
            std::uint64_t first;
        };
        std::vector<StoredBatch> stored;  // Jacobi: the lines of this chain, for every iteration
        if (shots > 0 && !resumed) {
            auto shot_progress = [&](std::uint64_t done) {
                if (opt.progress)
                    opt.progress(double(work_before + work_done + done) / double(work_total));
            };
            FirstShotCounts fs = first_shot(ps, batcher, opt.seed, first_ray, shots,
                                            double(inject) * space.share,
                                            shot_emitters, counters, batch, sol.times,
                                            shot_progress);
            if (pass == 0) sol.counts.first_shot_rays += fs.rays;
            work_done += shots;
            if (jacobi) counters.next_iteration(crossing_scale, false);  // bank the first shot
        }
        // a batch ends where the flush begins
        auto batch_lines = [&](std::uint64_t first) {
            const std::uint64_t stop = first < flush_from ? flush_from : first_line + lines;
            return std::min<std::uint64_t>(line_batch, stop - first);
        };
        // The next batch is intersected (kernels, then its hits sorted on the host) on a worker
        // while this one's sends are made and transferred: the transfer and the sorting run on
        // one core each, and would leave the other idle. Only the worker touches the batcher
        // until it is joined; its times are its own until then.
        BatchHits bh_next;
        StageTimes times_next;
        std::future<void> intersecting;
        auto intersect_ahead = [&](std::uint64_t first) {
            times_next = StageTimes{};
            intersecting = std::async(std::launch::async, [&batcher, &bh_next, &times_next, first,
                                                           n = batch_lines(first)] {
                batcher.run(first, static_cast<std::uint32_t>(n), bh_next, times_next);
            });
        };
        if (start_line < first_line + lines) intersect_ahead(start_line);
        for (std::uint64_t first = start_line, n = 0; first < first_line + lines; first += n) {
            if (first >= flush_from) counters.stop_emission();  // (idempotent)
            n = batch_lines(first);
            intersecting.get();  // rethrows what the worker threw
            std::swap(bh, bh_next);
            sol.times.intersect += times_next.intersect;
            sol.times.merge += times_next.merge;
            sol.times.line_generation += times_next.line_generation;
            if (first + n < first_line + lines) intersect_ahead(first + n);
            auto t0 = std::chrono::steady_clock::now();
            static_sends.clear();
            send_offsets.assign(n + 1, 0);
            for (std::uint32_t i = 0; i < n; ++i) {
                append_sends(bh.static_hits.data() + bh.static_offsets[i],
                             bh.static_offsets[i + 1] - bh.static_offsets[i], roles, static_sends);
                send_offsets[i + 1] = static_cast<std::uint32_t>(static_sends.size());
                for (std::size_t k = send_offsets[i]; k < static_sends.size(); ++k)
                    sol.counts.lost_sends += static_sends[k].to == kNoReceiver;
                if (bh.dynamic_offsets[i + 1] > bh.dynamic_offsets[i]) ++sol.counts.motion_volume_lines;
            }
            sol.times.merge += seconds_since(t0);
            sol.counts.static_hits += bh.static_hits.size();
            sol.counts.dynamic_hits += bh.dynamic_hits.size();
            sol.counts.overflow_lines += bh.overflow_lines;

            auto t1 = std::chrono::steady_clock::now();
            sol.counts.sends += transfer_on_threads(first, bank_every, bh, send_offsets, static_sends, roles,
                                                    counters, n_frames, threads);
            sol.times.transfer += seconds_since(t1);
            work_done += n;
            if (opt.progress) opt.progress(double(work_before + work_done) / double(work_total));
            if (jacobi) {
                stored.push_back({std::move(bh), static_sends, send_offsets, first});
                bh = BatchHits{};
            }
            else if (opt.at_boundary && first + n < first_line + lines)
                opt.at_boundary([&] { return snapshot(chain, first + n, &counters); });
        }
        sol.counter_bytes = std::max(sol.counter_bytes, counters.bytes());
        // Jacobi: the further bounces, over the same lines
        if (jacobi) {
            double first_bounce = -1.0;
            for (int it = 1; it < opt.max_iterations; ++it) {
                const double received = counters.next_iteration(crossing_scale);
                if (first_bounce < 0.0) first_bounce = received;
                if (!(received > 1e-5 * first_bounce)) break;
                auto t1 = std::chrono::steady_clock::now();
                for (const auto& sb : stored)
                    sol.counts.sends += transfer_on_threads(sb.first, bank_every, sb.hits, sb.offsets, sb.sends, roles,
                                                            counters, n_frames, threads);
                sol.times.transfer += seconds_since(t1);
                ++sol.counts.iterations;
            }
        }
        if (!jacobi) {  // fair receivers for static patches crossed once (patch_rays.h)
            const std::vector<std::uint32_t> once = counters.needing_receivers(static_patches);
            if (!once.empty())
                counters.give_receivers(once, draw_receivers(ps, roles, batcher, opt.seed, chain << 32,
                                                             once, n_frames, batch, sol.times));
        }
        counters.close_chain();
        add_chain_radiosity(ps, pool_members, counters, frame_offset, sum, sumsq);
        if (chain + 1 < M && opt.at_boundary)
            opt.at_boundary([&] {
                SolverCheckpoint cp = snapshot(chain + 1, N * (chain + 1) / M, nullptr);
                cp.counters.receivers = counters.receivers();  // the next chain carries them on
                return cp;
            });
        resume = nullptr;
    }
    sol.counts.lines += static_cast<std::uint64_t>(std::llround(double(N) * space.share));
    // the next pass starts afresh
    if (pass + 1 < passes && opt.at_boundary) {
        opt.at_boundary([&] {
            SolverCheckpoint cp = snapshot(0, 0, nullptr);
            cp.pass = pass + 1;
            return cp;
        });
    }
}

}  // namespace

std::uint32_t bundle_side_of(const SolveOptions& opt, const PatchScene& ps) {
    return opt.bundle_side > 0 ? opt.bundle_side : bundle_side_for(ps.radius, ps.patch_size);
}

Solution solve(ClContext& cl, const PatchScene& ps, const SolveOptions& opt) {
    if (opt.lines == 0) throw UsageError("--lines must be at least 1");
    if (opt.batch == 0) throw UsageError("the batch size must be at least 1");
    if (opt.error_batches < 1 || opt.error_batches > 1024)
        throw UsageError("--error-batches must be from 1 to 1024");
    if (!(opt.first_shot >= 0.0) || opt.first_shot > 100.0)
        throw UsageError("--first-shot must be a fraction of --lines from 0 to 100");
    if (!(opt.flush >= 0.0) || !(opt.flush < 1.0))
        throw UsageError("the flush fraction must be from 0 to below 1");
    Solution sol;
    sol.frames = ps.frames;
    sol.patches = ps.patch_count();
    sol.lines = opt.lines;
    sol.seed = opt.seed;
    const int k = ps.frames.count();
    const std::size_t n = std::size_t(k) * sol.patches * 3;
    std::vector<double> sum(n, 0.0), sumsq(n, 0.0);
    if (opt.group < 0) throw UsageError("--group must be positive");
    const int group = opt.independent ? 1 : (opt.group > 0 ? std::min(opt.group, k) : k);
    const int passes = (k + group - 1) / group;
    {  // counters of one group (float x 3 + double per patch, frame, channel), and the sums and
       // answers of every frame: refuse what the machine cannot hold, with what to change
        const double need = double(sol.patches) * 3.0 * (20.0 * group + 32.0 * k);
        const double have = double(physical_memory_bytes());
        if (have > 0.0 && need > 0.75 * have)
            throw InputError("solving " + std::to_string(sol.patches) + " patches x " +
                             std::to_string(group) + " frames together needs about " +
                             std::to_string(int(need / 1e9 + 1.0)) + " GB, more than this machine's " +
                             std::to_string(int(have / 1e9)) +
                             " GB allow: solve fewer frames together (--group K), choose fewer "
                             "frames (--frames) or a larger --patch-size");
    }
    const SolverCheckpoint* resume = opt.resume;
    if (resume) {
        if (resume->pass < 0 || resume->pass >= passes || resume->chain >= chain_count(opt) ||
            resume->sum.size() != n || resume->sumsq.size() != n)
            throw InputError("the checkpoint does not fit this solve");
        sum = resume->sum;
        sumsq = resume->sumsq;
        sol.counts = resume->counts;
        sol.times = resume->times;
    }
    for (int g = resume ? resume->pass : 0; g < passes; ++g) {
        const int first = g * group;
        solve_pass(cl, ps, opt, first, std::min(group, k - first), sol, g, passes, sum, sumsq,
                   resume && resume->pass == g ? resume : nullptr);
    }
    // the mean of the chains, and its standard error from their spread
    const double M = double(chain_count(opt));
    sol.error_batches = static_cast<int>(M);
    sol.radiosity.resize(n);
    if (M > 1) sol.standard_error.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double mean = sum[i] / M;
        sol.radiosity[i] = static_cast<float>(mean);
        if (M > 1) {
            const double var = std::max(0.0, (sumsq[i] - M * mean * mean) / (M - 1.0));
            sol.standard_error[i] = static_cast<float>(std::sqrt(var / M));
        }
    }
    return sol;
}

int estimate_group_knee(ClContext& cl, const PatchScene& ps, const SolveOptions& opt) {
    const int k = ps.frames.count();
    SolveOptions quick = opt;
    quick.lines = std::max<std::uint64_t>(2000, std::min<std::uint64_t>(20000, opt.lines / 20));
    quick.error_batches = 1;
    quick.group = 0;
    quick.independent = false;
    quick.progress = nullptr;
    std::vector<std::pair<int, double>> per_frame;
    {  // warm-up: kernel builds and first launches are not part of any group's cost
        PatchScene one = ps;
        solve(cl, one, quick);
    }
    for (int g = 1;; g *= 2) {
        const int n = std::min(g, k);
        PatchScene part = ps;
        part.frames.last = part.frames.first + n - 1;
        for (auto& mg : part.groups) {  // the group's per-frame tables, first n frames
            mg.forward.resize(std::size_t(n));
            mg.inverse.resize(std::size_t(n));
            mg.frame_boxes.resize(std::size_t(n) * 6);
        }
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
