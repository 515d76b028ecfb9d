// line_params.h — the line space as the kernels take it (the scene's bounding sphere and box, a
// seed, the construction: lines through the sphere or parallel bundles), and how bundles are
// sized and packed into launches.
#pragma once
#include <cstddef>
#include <cstdint>

#include "engine/line_constructions.h"
#include "engine/patch_scene.h"

namespace mflm {

// The bounding sphere and box of a scene with a seed and the line construction, as the kernels
// take it: bundle_side 0 = lines through two uniform points on the sphere, M = parallel bundles
// of M x M lines (mf_bundle_line).
MfLineParams line_params(const PatchScene& ps, std::uint64_t seed, std::uint32_t bundle_side = 0);

// Bundle lines: the expected share of a bundle's M x M lines that meet the scene's box (Cauchy:
// a convex body's mean projected area is S/4; the grid covers the square (2R)^2), so that many
// lines of the sphere construction have the same density.
double bundle_line_share(const PatchScene& ps);

// The bundle side that makes a bundle's cells about a patch wide, 2R / patch_size rounded down
// (within 2 .. 4096): as accurate per line as the sphere's lines, or more, on every scene of data/
// measured (docs/benchmarks.md); narrower cells put several lines of one direction on a patch
// and lose accuracy, wider ones waste nothing but speed.
std::uint32_t bundle_side_for(double radius, double patch_size);

// intersect_bundles_static: a work-item traverses the hierarchy once for a packet of up to
// kMaxBundlesPerItem bundles (MF_PACKET; more bundles share each node fetch) over one strip of
// their rows; a bundle of side M has bundle_strips(M) = min(8, M / 32) strips, and a launch aims
// at kBundleItems work-items (two cores: fewer leave one idle behind a heavy packet, more repeat
// the traversal).
constexpr std::size_t kMaxBundlesPerItem = 64;
constexpr std::size_t kBundleItems = 8;
std::uint32_t bundle_strips(std::uint32_t bundle_side);

// Bundles of side M: how many a batch should hold for the static kernel (about kBundleItems
// packets, or strips of them, a launch).
std::uint32_t bundles_per_batch(std::uint32_t bundle_side);

}  // namespace mflm
