// line_params.cpp — the kernels' line parameters and the sizing of bundles.
#include "engine/line_params.h"

#include <algorithm>
#include <cmath>

namespace mflm {

MfLineParams line_params(const PatchScene& ps, std::uint64_t seed, std::uint32_t bundle_side) {
    MfLineParams p{};
    for (int a = 0; a < 3; ++a) {
        p.centre[a] = ps.centre[a];
        p.box_min[a] = ps.box_min[a];
        p.box_max[a] = ps.box_max[a];
    }
    p.radius = ps.radius;
    p.seed_lo = static_cast<mf_u32>(seed & 0xffffffffu);
    p.seed_hi = static_cast<mf_u32>(seed >> 32);
    p.bundle_side = bundle_side;
    return p;
}

double bundle_line_share(const PatchScene& ps) {
    const double r = ps.radius;
    return ps.box_area() / (16.0 * r * r);
}

std::uint32_t bundle_side_for(double radius, double patch_size) {
    const double side = patch_size > 0.0 ? std::floor(2.0 * radius / patch_size) : 2.0;
    return static_cast<std::uint32_t>(std::clamp(side, 2.0, 4096.0));
}

std::uint32_t bundle_strips(std::uint32_t side) { return std::max<std::uint32_t>(1, std::min(8u, side / 32)); }

std::uint32_t bundles_per_batch(std::uint32_t bundle_side) {
    const std::size_t packets = std::max<std::size_t>(1, kBundleItems / bundle_strips(bundle_side));
    return static_cast<std::uint32_t>(packets * kMaxBundlesPerItem);
}

}  // namespace mflm
