// batch_pipeline.h — a chain's global lines in batches, ready for the transfer: the next batch
// is intersected on a worker (kernels, then its hits sorted, then its static visibility lists
// made sends) while this one is transferred, frame by frame, on the transfer threads.
#pragma once
#include <cstdint>
#include <future>
#include <vector>

#include "engine/line_batch.h"
#include "engine/multipath_transfer.h"
#include "engine/solver.h"
#include "engine/visibility_list.h"

namespace mflm {

// One batch of lines: their hits, and every line's static visibility list as sends.
struct LineBatch {
    std::uint64_t first = 0;  // the first line index
    BatchHits hits;
    std::vector<Send> static_sends;
    std::vector<std::uint32_t> send_offsets;  // line i: static_sends[send_offsets[i] .. [i + 1])
    SolveCounts counts;  // its hits, lines through a motion volume, static sends to no one
};

class BatchPipeline {
public:
    // Lines [first, end) in batches of at most `batch` lines (a chain's flush may begin inside
    // one: the transfer takes a batch's lines in two runs, transfer_batch's begin and end).
    BatchPipeline(LineBatcher& batcher, const PatchRoles& roles, std::uint64_t first,
                  std::uint64_t end, std::uint32_t batch);
    ~BatchPipeline();
    bool done() const { return next_first_ >= end_; }
    // The next batch (valid until the next call): its intersection and sends joined, the one
    // after it started; the worker's times added to `times`.
    LineBatch& next(StageTimes& times);

private:
    std::uint32_t lines_from(std::uint64_t first) const;
    void intersect_ahead(std::uint64_t first);

    LineBatcher& batcher_;
    const PatchRoles& roles_;
    std::uint64_t next_first_, end_;
    std::uint32_t batch_;
    LineBatch current_;
    // Only the worker touches the batcher, ahead_ and ahead_times_ until it is joined: it
    // intersects a batch and makes its sends while the last one is transferred.
    LineBatch ahead_;
    StageTimes ahead_times_;
    std::future<void> intersecting_;
};

// A batch's static visibility lists as sends, and its counts (hits, lines through a motion
// volume, static sends to no one).
void make_static_sends(LineBatch& b, const PatchRoles& roles);

// Transfers lines [begin, end) of one batch (all of it by default) for all `n_frames` frames of
// the counters, the frames split over
// `threads` threads (each frame's counters are its own: the result does not depend on the
// split). Frames without a dynamic hit on a line share its static list; the others merge their
// own (the paper's visibility list per frame). Banks the float accumulators at every multiple of
// bank_every line indices. Returns the sends applied.
std::uint64_t transfer_batch(const LineBatch& b, std::uint64_t bank_every, const PatchRoles& roles,
                             MultipathCounters& counters, int n_frames, int threads,
                             std::uint32_t begin = 0, std::uint32_t end = ~0u);

}  // namespace mflm
