// solver.cpp — batches of global lines through the kernels, per-frame visibility lists, and the
// global multi-path transfer; frames split across threads (each frame's counters are its own, so
// the result does not depend on the thread count).
#include "engine/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "engine/first_shot.h"
#include "engine/multipath_transfer.h"
#include "util/error.h"

namespace mflm {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PatchRoles patch_roles(const PatchScene& ps) {
    PatchRoles r;
    const std::size_t P = ps.patch_count();
    r.can_send.resize(P);
    r.can_receive.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        const bool reflects = glm::any(glm::greaterThan(ps.reflectance[p], glm::vec3(0.0f)));
        const bool emits = glm::any(glm::greaterThan(ps.emission[p], glm::vec3(0.0f)));
        r.can_receive[p] = reflects;
        r.can_send[p] = reflects || emits;
    }
    return r;
}

// Transfers the lines of one batch for frames [fa, fb) of the counters.
void transfer_batch(const BatchHits& bh, const std::vector<std::uint32_t>& send_offsets,
                    const std::vector<Send>& static_sends, const PatchRoles& roles,
                    MultipathCounters& counters, int fa, int fb, std::uint64_t* n_sends) {
    std::vector<float> scratch;
    std::vector<MfHit> merged, frame_dyn;
    std::vector<Send> sends;
    std::uint64_t count = 0;
    for (std::uint32_t i = 0; i < bh.n; ++i) {
        const Send* ss = static_sends.data() + send_offsets[i];
        const std::size_t ns = send_offsets[i + 1] - send_offsets[i];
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

// One pass of all lines over frames [frame_offset, frame_offset + n_frames) of the range;
// writes those frames' radiosity into `sol`.
void solve_pass(ClContext& cl, const PatchScene& ps, const SolveOptions& opt, int frame_offset,
                int n_frames, Solution& sol, int pass, int passes) {
    const std::size_t P = ps.patch_count();
    const double per_crossing = ps.box_area() / (2.0 * double(opt.lines));  // E * S / (2N)
    const std::uint64_t shots = static_cast<std::uint64_t>(std::ceil(opt.first_shot * double(opt.lines)));
    // progress counts first-shot rays and global lines alike, over every pass
    const std::uint64_t work_before = std::uint64_t(pass) * (shots + opt.lines);
    const std::uint64_t work_total = std::uint64_t(passes) * (shots + opt.lines);
    std::vector<std::uint8_t> shot_emitters =
        shots > 0 ? first_shot_emitters(ps) : std::vector<std::uint8_t>(P, 0);
    std::vector<float> exit(3 * P), rho(3 * P);
    for (std::size_t p = 0; p < P; ++p)
        for (int c = 0; c < 3; ++c) {
            // emitters shot first carry no exit power on the global lines
            exit[3 * p + std::size_t(c)] =
                shot_emitters[p] ? 0.0f : static_cast<float>(double(ps.emission[p][c]) * per_crossing);
            rho[3 * p + std::size_t(c)] = ps.reflectance[p][c];
        }
    MultipathCounters counters(P, n_frames, std::move(exit), std::move(rho));
    sol.counter_bytes = std::max(sol.counter_bytes, counters.bytes());
    const PatchRoles roles = patch_roles(ps);
    LineBatcher batcher(cl, ps, opt.seed, frame_offset, n_frames);
    if (shots > 0) {
        auto shot_progress = [&](std::uint64_t done) {
            if (opt.progress) opt.progress(double(work_before + done) / double(work_total));
        };
        FirstShotCounts fs = first_shot(ps, batcher, opt.seed, shots, opt.lines, shot_emitters,
                                        counters, opt.batch, sol.times, shot_progress);
        sol.counts.first_shot_rays = fs.rays;
    }

    int threads = opt.threads > 0 ? opt.threads
                                  : std::max(1, int(std::thread::hardware_concurrency()));
    threads = std::min(threads, n_frames);
    BatchHits bh;
    std::vector<Send> static_sends;
    std::vector<std::uint32_t> send_offsets;
    for (std::uint64_t first = 0; first < opt.lines; first += opt.batch) {
        const auto n = static_cast<std::uint32_t>(std::min<std::uint64_t>(opt.batch, opt.lines - first));
        batcher.run(first, n, bh, sol.times);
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
        std::vector<std::uint64_t> sends(std::size_t(threads), 0);
        if (threads == 1) {
            transfer_batch(bh, send_offsets, static_sends, roles, counters, 0, n_frames, &sends[0]);
        } else {
            std::vector<std::thread> pool;
            for (int t = 0; t < threads; ++t) {
                int fa = n_frames * t / threads, fb = n_frames * (t + 1) / threads;
                pool.emplace_back(transfer_batch, std::cref(bh), std::cref(send_offsets),
                                  std::cref(static_sends), std::cref(roles), std::ref(counters),
                                  fa, fb, &sends[std::size_t(t)]);
            }
            for (auto& th : pool) th.join();
        }
        for (auto s : sends) sol.counts.sends += s;
        sol.times.transfer += seconds_since(t1);
        if (opt.progress)
            opt.progress(double(work_before + shots + first + n) / double(work_total));
    }
    sol.counts.lines += opt.lines;
    for (int f = 0; f < n_frames; ++f)
        for (std::size_t p = 0; p < P; ++p)
            for (int c = 0; c < 3; ++c)
                sol.radiosity[(std::size_t(frame_offset + f) * P + p) * 3 + std::size_t(c)] =
                    ps.emission[p][c] + counters.accumulated(p, f, c) / ps.area[p];
}

}  // namespace

Solution solve(ClContext& cl, const PatchScene& ps, const SolveOptions& opt) {
    if (opt.lines == 0) throw UsageError("--lines must be at least 1");
    if (opt.batch == 0) throw UsageError("the batch size must be at least 1");
    if (!(opt.first_shot >= 0.0) || opt.first_shot > 100.0)
        throw UsageError("--first-shot must be a fraction of --lines from 0 to 100");
    Solution sol;
    sol.frames = ps.frames;
    sol.patches = ps.patch_count();
    sol.lines = opt.lines;
    sol.seed = opt.seed;
    const int k = ps.frames.count();
    sol.radiosity.assign(std::size_t(k) * sol.patches * 3, 0.0f);
    if (opt.independent) {
        for (int f = 0; f < k; ++f)
            solve_pass(cl, ps, opt, f, 1, sol, f, k);
    } else {
        solve_pass(cl, ps, opt, 0, k, sol, 0, 1);
    }
    return sol;
}

}  // namespace mflm
