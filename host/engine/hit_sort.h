// hit_sort.h — turning the kernels' appended hits into per-line lists sorted along each line:
// a counting sort by slot (a line, or a dynamic task), then each line's few hits sorted on
// integer keys.
#pragma once
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstring>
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

// A hit as one integer that orders like hit_before: t (in [0, 1], so its bits order as the
// number once -0 is +0), then front before back, then the patch.
inline std::uint64_t hit_key(const MfHit& h) {
    const float t = h.t + 0.0f;
    std::uint32_t bits;
    std::memcpy(&bits, &t, sizeof bits);
    const std::uint32_t side = (h.patch_side & MF_FRONT_BIT) ? 0u : MF_FRONT_BIT;
    return (std::uint64_t(bits) << 32) | side | (h.patch_side & MF_PATCH_MASK);
}
inline MfHit hit_of_key(std::uint64_t k) {
    MfHit h;
    const auto bits = static_cast<std::uint32_t>(k >> 32);
    std::memcpy(&h.t, &bits, sizeof bits);
    const auto low = static_cast<std::uint32_t>(k);
    h.patch_side = (low & MF_PATCH_MASK) | ((low & MF_FRONT_BIT) ? 0u : MF_FRONT_BIT);
    return h;
}

// Sorts one line's hits along it (hit_before): the few a line has on integer keys, without
// branches on the data up to four (a sorting network), std::sort past 16. (Inline: it runs once
// per line of every bundle batch.)
inline void sort_along_line(MfHit* b, MfHit* e) {
    const std::ptrdiff_t n = e - b;
    if (n < 2) return;
    if (n > 16) {
        std::sort(b, e, [](const MfHit& x, const MfHit& y) { return hit_before(x, y); });
        return;
    }
    std::uint64_t k[16];
    for (std::ptrdiff_t i = 0; i < n; ++i) k[i] = hit_key(b[i]);
    auto swap_if = [&](int i, int j) {
        const std::uint64_t lo = std::min(k[i], k[j]), hi = std::max(k[i], k[j]);
        k[i] = lo;
        k[j] = hi;
    };
    if (n == 2) {
        swap_if(0, 1);
    } else if (n == 3) {
        swap_if(0, 1);
        swap_if(1, 2);
        swap_if(0, 1);
    } else if (n == 4) {
        swap_if(0, 1);
        swap_if(2, 3);
        swap_if(0, 2);
        swap_if(1, 3);
        swap_if(1, 2);
    } else {
        for (std::ptrdiff_t i = 1; i < n; ++i) {
            const std::uint64_t v = k[i];
            std::ptrdiff_t j = i;
            for (; j > 0 && v < k[j - 1]; --j) k[j] = k[j - 1];
            k[j] = v;
        }
    }
    for (std::ptrdiff_t i = 0; i < n; ++i) b[i] = hit_of_key(k[i]);
}


// Dynamic hits by frame, then along the line.
inline bool frame_hit_before(const FrameHit& a, const FrameHit& b) {
    if (a.frame != b.frame) return a.frame < b.frame;
    return hit_before(a.hit, b.hit);
}

}  // namespace mflm
