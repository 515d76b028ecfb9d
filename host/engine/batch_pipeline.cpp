// batch_pipeline.cpp — batches intersected ahead on a worker; one batch transferred frame by
// frame on the transfer threads.
#include "engine/batch_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "util/clock.h"
#include "util/parallel.h"

namespace mflm {
namespace {

// lines ahead whose counters are fetched while a line is applied
constexpr std::uint32_t kPrefetchAhead = 2;

// Whether the dynamic hits from `dyn` on are frame g's, and exactly `hits` (to the bit).
bool same_frame_hits(const FrameHit* dyn, const FrameHit* end, int g, const std::vector<MfHit>& hits) {
    if (std::size_t(end - dyn) < hits.size()) return false;
    for (std::size_t k = 0; k < hits.size(); ++k)
        if (int(dyn[k].frame) != g || std::memcmp(&dyn[k].hit, &hits[k], sizeof(MfHit)) != 0) return false;
    return hits.size() == std::size_t(end - dyn) || int(dyn[hits.size()].frame) != g;
}

// Transfers lines [begin, end) of one batch for frames [fa, fb) of the counters.
void transfer_frames(const LineBatch& b, std::uint32_t begin, std::uint32_t end, std::uint64_t bank_every,
                     const PatchRoles& roles, MultipathCounters& counters, int fa, int fb, std::uint64_t* n_sends) {
    const BatchHits& bh = b.hits;
    std::vector<float> scratch;
    std::vector<MfHit> merged, frame_dyn;
    std::vector<Send> sends;
    std::uint64_t count = 0;
    // banked at fixed line indices (multiples of bank_every), so batch sizes and checkpoints
    // change no rounding
    std::uint64_t next_bank = (b.first + begin + bank_every - 1) / bank_every * bank_every;
    for (std::uint32_t i = begin; i < end; ++i) {
        if (b.first + i == next_bank) {
            counters.bank_accumulated(fa, fb);
            next_bank += bank_every;
        }
        const Send* ss = b.static_sends.data() + b.send_offsets[i];
        const std::size_t ns = b.send_offsets[i + 1] - b.send_offsets[i];
        if (i + kPrefetchAhead < bh.n) {
            const std::uint32_t a = b.send_offsets[i + kPrefetchAhead];
            counters.prefetch(b.static_sends.data() + a, b.send_offsets[i + kPrefetchAhead + 1] - a, fa, fb);
        }
        const FrameHit* dyn = bh.dynamic_hits.data() + bh.dynamic_offsets[i];
        const FrameHit* dyn_end = bh.dynamic_hits.data() + bh.dynamic_offsets[i + 1];
        // frames with no dynamic hit on this line share the static visibility list
        while (dyn != dyn_end && int(dyn->frame) < fa) ++dyn;
        int f = fa;
        while (f < fb) {
            const int next_dyn = (dyn != dyn_end) ? std::min(int(dyn->frame), fb) : fb;
            if (next_dyn > f) {
                counters.apply(ss, ns, f, next_dyn, scratch);
                count += ns * std::size_t(next_dyn - f);
                f = next_dyn;
                continue;
            }
            // frame f has dynamic hits: its own visibility list, which the frames after it whose
            // dynamic hits are the same (an object at rest over them) share
            frame_dyn.clear();
            while (dyn != dyn_end && int(dyn->frame) == f) frame_dyn.push_back((dyn++)->hit);
            int g = f + 1;
            while (g < fb && same_frame_hits(dyn, dyn_end, g, frame_dyn)) {
                dyn += frame_dyn.size();
                ++g;
            }
            merge_lists(bh.static_hits.data() + bh.static_offsets[i],
                        bh.static_offsets[i + 1] - bh.static_offsets[i], frame_dyn.data(),
                        frame_dyn.size(), merged);
            sends.clear();
            append_sends(merged.data(), merged.size(), roles, sends);
            counters.apply(sends.data(), sends.size(), f, g, scratch);
            count += sends.size() * std::size_t(g - f);
            f = g;
        }
    }
    *n_sends = count;
}

}  // namespace

BatchPipeline::BatchPipeline(LineBatcher& batcher, const PatchRoles& roles, std::uint64_t first,
                             std::uint64_t end, std::uint32_t batch)
    : batcher_(batcher), roles_(roles), next_first_(first), end_(end), batch_(batch) {
    if (!done()) intersect_ahead(first);
}

BatchPipeline::~BatchPipeline() {
    if (intersecting_.valid()) intersecting_.wait();  // (what it threw is dropped with it)
}

std::uint32_t BatchPipeline::lines_from(std::uint64_t first) const {
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(batch_, end_ - first));
}

void BatchPipeline::intersect_ahead(std::uint64_t first) {
    ahead_times_ = StageTimes{};
    intersecting_ = std::async(std::launch::async, [this, first, n = lines_from(first)] {
        ahead_.first = first;
        batcher_.run(first, n, ahead_.hits, ahead_times_);
        const auto t0 = std::chrono::steady_clock::now();
        make_static_sends(ahead_, roles_);
        ahead_times_.merge += seconds_since(t0);
    });
}

void make_static_sends(LineBatch& b, const PatchRoles& roles) {
    const BatchHits& bh = b.hits;
    const std::uint32_t n = bh.n;
    SolveCounts& counts = b.counts;
    counts = SolveCounts{};
    b.static_sends.clear();
    b.send_offsets.assign(n + 1, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
        append_sends(bh.static_hits.data() + bh.static_offsets[i], bh.static_offsets[i + 1] - bh.static_offsets[i],
                     roles, b.static_sends);
        b.send_offsets[i + 1] = static_cast<std::uint32_t>(b.static_sends.size());
        for (std::size_t k = b.send_offsets[i]; k < b.static_sends.size(); ++k)
            counts.lost_sends += b.static_sends[k].to == kNoReceiver;
        if (bh.dynamic_offsets[i + 1] > bh.dynamic_offsets[i]) ++counts.motion_volume_lines;
    }
    counts.static_hits += bh.static_hits.size();
    counts.dynamic_hits += bh.dynamic_hits.size();
    counts.overflow_lines += bh.overflow_lines;
}

LineBatch& BatchPipeline::next(StageTimes& times) {
    intersecting_.get();  // rethrows what the worker threw
    std::swap(current_, ahead_);
    times += ahead_times_;
    next_first_ = current_.first + current_.hits.n;
    if (!done()) intersect_ahead(next_first_);
    return current_;
}

std::uint64_t transfer_batch(const LineBatch& b, std::uint64_t bank_every, const PatchRoles& roles,
                             MultipathCounters& counters, int n_frames, int threads, std::uint32_t begin,
                             std::uint32_t end) {
    end = std::min(end, b.hits.n);
    if (begin >= end) return 0;
    std::vector<std::uint64_t> sends(std::size_t(threads), 0);
    run_on_threads(threads, [&](int t) {
        transfer_frames(b, begin, end, bank_every, roles, counters, n_frames * t / threads,
                        n_frames * (t + 1) / threads, &sends[std::size_t(t)]);
    });
    std::uint64_t total = 0;
    for (auto v : sends) total += v;
    return total;
}

}  // namespace mflm
