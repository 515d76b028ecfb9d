// hit_sort.h — turning the kernels' appended hits into per-line lists sorted along each line:
// a counting sort by slot (a line, or a dynamic task), then each line's few hits sorted on
// integer keys.
#pragma once
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "engine/line_batch.h"

namespace mflm {

// Hits appended by kernels, by slot (a counting sort, MF_OVERFLOW_SLOT masked off): `runs` runs
// of them, run r at h + r * stride holding counts[r]; out[start[s] .. start[s + 1]) are slot s's,
// in the order they were appended. With 0 < split < runs, runs [0, split) and [split, runs) hold
// disjoint slots and are counted and placed on two threads. `at` is scratch (kept by the caller,
// so a batch does not allocate it anew).
template <class Out, class Convert>
void bucket_by_slot(const MfFrameHit* h, std::size_t stride, const std::uint32_t* counts,
                    std::size_t runs, std::size_t slots, std::vector<std::uint32_t>& start,
                    std::vector<Out>& out, Convert convert, std::vector<std::uint32_t>& at,
                    std::size_t split = 0) {
    start.assign(slots + 1, 0);
    auto count = [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r)
            for (std::size_t x = 0; x < counts[r]; ++x) ++start[(h[r * stride + x].slot & ~MF_OVERFLOW_SLOT) + 1];
    };
    auto place = [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r)
            for (std::size_t x = 0; x < counts[r]; ++x) {
                const MfFrameHit& e = h[r * stride + x];
                out[at[e.slot & ~MF_OVERFLOW_SLOT]++] = convert(e);
            }
    };
    const bool two = split > 0 && split < runs;
    auto both = [&](auto pass) {
        if (!two) return pass(0, runs);
        std::thread helper([&] { pass(split, runs); });
        pass(0, split);
        helper.join();
    };
    both(count);
    for (std::size_t k = 0; k < slots; ++k) start[k + 1] += start[k];
    out.resize(start[slots]);
    at.assign(start.begin(), start.end() - 1);
    both(place);
}

// Sorts one line's hits along it (hit_before): the few a line has on integer keys, without
// branches on the data up to four (a sorting network), std::sort past 16.
void sort_along_line(MfHit* b, MfHit* e);

// Dynamic hits by frame, then along the line.
inline bool frame_hit_before(const FrameHit& a, const FrameHit& b) {
    if (a.frame != b.frame) return a.frame < b.frame;
    return hit_before(a.hit, b.hit);
}

}  // namespace mflm
