// line_constructions.h — the host's side of the two line constructions: a bundle's direction,
// basis and grid offset (made here and uploaded; the kernels lay its lines out with
// mf_bundle_cell_line), and line `index` of either construction for the C++ reference.
#pragma once
#include <cmath>
#include <cstdint>

#include "shared/mflm_shared.h"

namespace mflm {

/* Roberts' R2 sequence (the plastic number's Kronecker sequence) in 64-bit fixed point: point k
   is frac(shift + k (1/g, 1/g^2)), g^3 = g + 1; any run of consecutive points spreads evenly over
   the unit square. Exact integer arithmetic. */
constexpr mf_u64 kR2StepU = 0xc13fa9a902a63001ull;
constexpr mf_u64 kR2StepV = 0x91e10da5c79e7801ull;
/* Bundles whose R2 points are dealt out in a random order (a power of two) */
constexpr mf_u32 kBundleDeal = 128u;

/* Bundle `index` of the seed (made by the host only: the kernels read the bundles uploaded).
   Its direction: an R2 point shifted by the seed (Philox stream 2), mapped onto the sphere by
   equal area. Each run of kBundleDeal bundles takes the run's R2 points in a random order
   (Philox stream 3): the runs cover the directions evenly, where independent directions leave a
   mesh's mean to a few hundred random draws (the noise that moves neighbouring patches
   together), and the next bundle's direction is nearly independent of this one's, as the
   multi-path rule needs (a patch sends all its unshot power on its next crossing, about the
   next bundle's: R2 points in sequence, each a fixed step from the last, biased it by 2%).
   Then the basis of Duff et al. 2017 ("Building an orthonormal basis, revisited") and the
   grid's offset (Philox stream 1). */
inline MfBundle mf_bundle(const MfLineParams* prm, mf_u64 index) {
    MfRandom r;
    mf_random_init(&r, index / kBundleDeal, 3u, prm->seed_lo, prm->seed_hi);
    mf_u32 deal[kBundleDeal];
    for (mf_u32 k = 0; k < kBundleDeal; ++k) deal[k] = k;
    for (mf_u32 k = kBundleDeal - 1; k > 0; --k) {  /* Fisher-Yates */
        const mf_u32 j = (mf_u32)(mf_random_uniform(&r) * (float)(k + 1));
        const mf_u32 t = deal[k];
        deal[k] = deal[j < k ? j : k];
        deal[j < k ? j : k] = t;
    }
    const mf_u64 point = index - index % kBundleDeal + deal[index % kBundleDeal];
    mf_random_init(&r, 0u, 2u, prm->seed_lo, prm->seed_hi);
    const mf_u64 shift_u = (mf_u64)(mf_random_uniform(&r) * 16777216.0f) << 40;
    const mf_u64 shift_v = (mf_u64)(mf_random_uniform(&r) * 16777216.0f) << 40;
    const float z = (float)((shift_u + point * kR2StepU) >> 40) * (2.0f / 16777216.0f) - 1.0f;
    const float phi = (float)((shift_v + point * kR2StepV) >> 40) * (6.28318530717958647692f / 16777216.0f);
    const float s = MF_SQRT(1.0f - z * z);
    MfBundle b;
    b.d[0] = s * std::cos(phi);
    b.d[1] = s * std::sin(phi);
    b.d[2] = z;
    mf_random_init(&r, index, 1u, prm->seed_lo, prm->seed_hi);
    const float sign = b.d[2] >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (sign + b.d[2]);
    const float c = b.d[0] * b.d[1] * a;
    b.u[0] = 1.0f + sign * b.d[0] * b.d[0] * a;
    b.u[1] = sign * c;
    b.u[2] = -sign * b.d[0];
    b.v[0] = c;
    b.v[1] = sign + b.d[1] * b.d[1] * a;
    b.v[2] = -b.d[1];
    b.jx = mf_random_uniform(&r);
    b.jy = mf_random_uniform(&r);
    b.h = (2.0f * prm->radius) / (float)prm->bundle_side;
    return b;
}

/* Line `index` of the bundle construction (host only): bundle index / M^2, cell index % M^2 row by row. */
inline MfLine mf_bundle_line(const MfLineParams* prm, mf_u64 index) {
    const mf_u64 side = prm->bundle_side, cells = side * side;
    const MfBundle b = mf_bundle(prm, index / cells);
    const mf_u64 c = index % cells;
    return mf_bundle_cell_line(prm, &b, (mf_u32)(c / side), (mf_u32)(c % side));
}

/* Line `index` of whichever construction prm names. */
inline MfLine mf_line(const MfLineParams* prm, mf_u64 index) {
    return prm->bundle_side > 0u ? mf_bundle_line(prm, index) : mf_global_line(prm, index);
}

}  // namespace mflm
