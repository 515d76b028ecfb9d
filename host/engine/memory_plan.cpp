// memory_plan.cpp — the solve's memory, reckoned from its sizes (bytes per patch and frame of
// each table the solver allocates: multipath_transfer.h, chain_sums.h, solver.h, io/radani.cpp).
#include "engine/memory_plan.h"

#include <algorithm>
#include <cstdio>

#include "engine/line_plan.h"
#include "util/error.h"

namespace mflm {
namespace {

// Per patch and frame solved together: the chain's counters under the multi-path rule (unshot,
// accumulated and shot-exit floats and the banked total, a double, per channel; the chain end's
// two receivers) and the pass's sums of the chains (sum and square, doubles, per channel).
// Jacobi keeps the first-shot deposits (double, and their mirror), the per-crossing deposit and
// each patch's crossings besides.
constexpr double kCounterBytesMultiPath = 3.0 * (4 + 4 + 4 + 8) + 2 * 4;
constexpr double kCounterBytesJacobi = kCounterBytesMultiPath + 3.0 * (8 + 8 + 4) + 4;
constexpr double kPassSumBytes = 3.0 * (8 + 8);
// Per animated row (material or deforming patch) and frame of a pass: reflectance, exit and
// crossing scale in the counters' rows.
constexpr double kRowBytesPerFrame = 3.0 * 4 + 3.0 * 4 + 4;
// Per patch and frame of the whole solve: the answer and its standard error (floats), held from
// the start; then either a checkpoint's copy of them and its file's bytes, or the .radani's
// bytes being written (the answers moved into the animation): twice more at the peak.
constexpr double kAnswerBytes = 3.0 * (4 + 4) * 3;
// Per patch, once: its record in the .radani (the animation's and the file's) and its vertices.
constexpr double kPatchRecordBytes = 2.0 * 96 + 64;
// The OpenCL runtime with its compiled kernels, and two batches of lines in flight (their hits,
// sorted lists and sends: bounded by the batch sizes of line_plan.cpp, not by the scene).
constexpr double kRuntimeBytes = 384.0 * 1024 * 1024;

double bvh_bytes(const Bvh& b) {
    // binary nodes and triangles on the host, the wide nodes and the triangles on the device
    return double(b.nodes.size()) * sizeof(MfBvhNode) * 2.0 + double(b.triangles.size()) * sizeof(MfTriangle) * 2.0;
}

}  // namespace

int requested_group(const PatchScene& ps, const SolveOptions& opt) {
    const int k = ps.state_count();
    return opt.independent ? 1 : (opt.group > 0 ? std::min(opt.group, k) : k);
}

MemoryPlan plan_memory(const PatchScene& ps, const SolveOptions& opt, std::uint64_t limit,
                       std::uint64_t in_use, bool checkpoints) {
    MemoryPlan plan;
    plan.limit = limit;
    plan.frames = ps.state_count();
    const double P = double(ps.patch_count()), S = double(plan.frames);
    double hierarchies = bvh_bytes(ps.static_bvh);
    for (const MotionGroup& g : ps.groups) hierarchies += bvh_bytes(g.bvh);
    const double rows = double(ps.material_frames.rows() + ps.deformed.rows());
    const double fixed = double(in_use) + hierarchies + kRuntimeBytes + P * kPatchRecordBytes + P * S * kAnswerBytes;
    // a checkpoint inside a chain copies the counters and sums, then writes them: three times
    const double counters = opt.transfer == TransferRule::Jacobi ? kCounterBytesJacobi : kCounterBytesMultiPath;
    const double per_frame = (P * (counters + kPassSumBytes) + rows * kRowBytesPerFrame) * (checkpoints ? 3.0 : 1.0);
    plan.fixed = static_cast<std::uint64_t>(fixed);
    plan.per_frame = static_cast<std::uint64_t>(per_frame);
    if (double(limit) < fixed + per_frame) return plan;  // group 0: not even one frame
    plan.group = static_cast<int>(std::min(S, std::floor((double(limit) - fixed) / per_frame)));
    return plan;
}

std::string gigabytes(std::uint64_t bytes) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f GB", double(bytes) / 1e9);
    return b;
}

void refuse_unless_one_frame_fits(const MemoryPlan& plan, std::size_t patches) {
    if (plan.group > 0) return;
    const std::string what = std::to_string(patches) + " patches x " + std::to_string(plan.frames) + " frames";
    if (plan.fixed >= plan.limit)  // the answers alone, whatever the group
        throw InputError("the answers of " + what + " alone need about " + gigabytes(plan.fixed) + ", over the " +
                         gigabytes(plan.limit) + " limit: solve the frames in parts (--frames A-B), give a larger "
                         "--patch-size, or a higher --memory-limit");
    throw InputError("this solve needs about " + gigabytes(plan.need(1)) + " even one frame at a time (" + what +
                     "), over the " + gigabytes(plan.limit) + " limit: give a larger --patch-size, fewer --frames, "
                     "or a higher --memory-limit");
}

}  // namespace mflm
