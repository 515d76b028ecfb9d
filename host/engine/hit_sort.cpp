// hit_sort.cpp — each line's hits sorted along it on integer keys.
#include "engine/hit_sort.h"

#include <algorithm>
#include <cstring>

namespace mflm {
namespace {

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

}  // namespace

void sort_along_line(MfHit* b, MfHit* e) {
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

}  // namespace mflm
