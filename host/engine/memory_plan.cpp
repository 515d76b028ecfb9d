// memory_plan.cpp — the solve's memory, reckoned from its sizes (bytes per patch and frame of
// each table the solver allocates: multipath_transfer.h, chain_sums.h, solver.h, io/radani.cpp).
#include "engine/memory_plan.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "engine/line_plan.h"
#include "util/bytes.h"
#include "util/error.h"

namespace mflm {
namespace {

// Per patch and frame solved together: the chain's counters under the multi-path rule (unshot,
// accumulated and shot-exit floats and the banked total, a double, per channel; the chain end's
// receiver) and the pass's sums of the chains (sum and square, doubles, per channel).
// Jacobi keeps the first-shot deposits (double, and their mirror), the per-crossing deposit and
// each patch's crossings besides.
constexpr double kCounterBytesMultiPath = 3.0 * (4 + 4 + 4 + 8) + 4;
constexpr double kCounterBytesJacobi = kCounterBytesMultiPath + 3.0 * (8 + 8 + 4) + 4;
constexpr double kPassSumBytes = 3.0 * (8 + 8);
// Per animated row (material or deforming patch) and frame of a pass: reflectance, exit and
// crossing scale in the counters' rows.
constexpr double kRowBytesPerFrame = 3.0 * 4 + 3.0 * 4 + 4;
// Per patch and frame of the whole solve: the answer and its standard error (floats), held from
// the start, moved into the animation and written to disk from there; a checkpoint's snapshot
// copies them (the files are streamed: io/binary_file.h).
constexpr double kAnswerBytes = 3.0 * (4 + 4);
// Per patch, once: its record in the .radani (the animation's and the file's) and its vertices.
constexpr double kPatchRecordBytes = 2.0 * 96 + 64;
// The OpenCL runtime with its compiled kernels, and two batches of lines in flight (their hits,
// sorted lists and sends: bounded by the batch sizes of line_plan.cpp, not by the scene).
constexpr double kRuntimeBytes = 384.0 * 1024 * 1024;
// The part of it resident once the device is open and the programs are loaded: PoCL 5's 79 MB
// (61 MB of its libraries' pages, 18 MB of its own), measured on this project's machine with the
// kernels' binaries kept. A first build (LLVM's heap) or a GPU driver holds more: the plan then
// counts that excess twice, on the safe side.
constexpr std::uint64_t kRuntimeStartBytes = 80ull * 1024 * 1024;
// Per patch and transfer thread, at a chain's end: close_frames' eight frames' columns (held in
// double, receivers) and one frame's arrays (X in double, rho, the receivers' in-counts and
// order), or add_chain's eight frames of accumulated power and one frame's radiosity -- the larger
// (multipath_chain_end.cpp, chain_sums.cpp).
constexpr double kChainEndBytesPerThread = 8 * (3.0 * 8 + 4) + 3.0 * 8 + 3.0 * 4 + 4 + 4;

// Per patch, the patch scene itself (area, normal, reflectance, emission, group, polygon with its
// texture coordinates, cover, pool), before any hierarchy.
constexpr double kPatchSceneBytes = 4 + 12 * 3 + 4 + sizeof(PatchPolygon) + 1 + 4;

// The fewest patches meshing cuts the scene into at `patch_size` (the mesher bounds a patch's
// edges in a mesh's own space by patch_size over the node's largest scale, so a patch covers at
// most that square there), and the scene's extent, both from the matrices `world`.
double least_patches(const Scene& scene, const std::vector<glm::mat4>& world, float patch_size, float* extent) {
    double patches = 0.0;
    glm::vec3 lo(FLT_MAX), hi(-FLT_MAX);
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        if (scene.nodes[n].mesh < 0) continue;
        // (a skinned or morphed node counts no patches, its rest pose may be far larger than its
        // pose; but its extent, which can only loosen least_states' tolerance)
        const bool posed = scene.posed(int(n));
        const glm::mat3 lin(world[n]);
        const double node_scale = std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
        double area = 0.0;
        for (const auto& prim : scene.meshes[std::size_t(scene.nodes[n].mesh)].primitives)
            for (std::size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
                const glm::vec3 p0 = prim.positions[prim.indices[k]], p1 = prim.positions[prim.indices[k + 1]],
                                p2 = prim.positions[prim.indices[k + 2]];
                const double a = 0.5 * double(glm::length(glm::cross(p1 - p0, p2 - p0)));
                if (std::isfinite(a)) area += a;
                for (const glm::vec3& p : {p0, p1, p2}) {
                    const glm::vec3 q(world[n] * glm::vec4(p, 1.0f));
                    lo = glm::min(lo, q);
                    hi = glm::max(hi, q);
                }
            }
        const double cut = double(patch_size) / node_scale;  // the mesher's local patch size
        if (!posed && cut > 0.0 && std::isfinite(cut)) patches += area / (cut * cut);
    }
    *extent = lo.x <= hi.x ? glm::length(hi - lo) : 0.0f;
    return patches;
}

// The fewest distinct states the frames can have: the solve finds a node moving when its matrix
// at some frame is off frame 0's by more than 1e-6 (of the scene's extent, for translations);
// such a node's frames differ where its matrices do. Judged here with a ten times looser
// tolerance (fewer moving nodes), by a hash of the moving nodes' matrices (a collision, fewer).
int least_states(const Scene& scene, const FrameRange& frames, float extent) {
    const std::vector<glm::mat4> first = scene.world_matrices(frames.time(frames.first));
    std::vector<char> moving(scene.nodes.size(), 0);
    const float tol = 1e-5f;
    for (int f = 1; f < frames.count(); ++f) {
        const std::vector<glm::mat4> world = scene.world_matrices(frames.time(frames.first + f));
        for (std::size_t n = 0; n < scene.nodes.size(); ++n)
            for (int c = 0; c < 4 && scene.nodes[n].mesh >= 0 && !moving[n]; ++c)
                for (int r = 0; r < 3; ++r)
                    if (std::fabs(world[n][c][r] - first[n][c][r]) > (c == 3 ? tol * extent : tol)) moving[n] = 1;
    }
    if (std::find(moving.begin(), moving.end(), 1) == moving.end()) return 1;
    std::unordered_set<std::uint64_t> seen;
    for (int f = 0; f < frames.count(); ++f) {
        const std::vector<glm::mat4> world = scene.world_matrices(frames.time(frames.first + f));
        std::uint64_t h = fnv1a(nullptr, 0);
        for (std::size_t n = 0; n < scene.nodes.size(); ++n)
            if (moving[n]) h = fnv1a(reinterpret_cast<const unsigned char*>(&world[n]), sizeof(glm::mat4), h);
        seen.insert(h);
    }
    return int(seen.size());
}

double bvh_bytes(const Bvh& b) {
    // binary nodes and triangles on the host, the wide nodes and the triangles on the device
    return double(b.nodes.size()) * sizeof(MfBvhNode) * 2.0 + double(b.triangles.size()) * sizeof(MfTriangle) * 2.0 +
           double(b.cells.size()) * sizeof(mf_u32) * 2.0;
}

}  // namespace

int requested_group(const PatchScene& ps, const SolveOptions& opt) {
    const int k = ps.state_count();
    return opt.independent ? 1 : (opt.group > 0 ? std::min(opt.group, k) : k);
}

MemoryPlan plan_memory(const PatchScene& ps, const SolveOptions& opt, std::uint64_t limit,
                       std::uint64_t in_use, int copies) {
    double hierarchies = bvh_bytes(ps.static_bvh);
    for (const MotionGroup& g : ps.groups) hierarchies += bvh_bytes(g.bvh);
    SolveSizes sizes;
    sizes.patches = double(ps.patch_count());
    sizes.frames = ps.state_count();
    sizes.rows = double(ps.material_frames.rows() + ps.deformed.rows());
    // (and the animation's copy of the deforming meshes' corners, made after the solve)
    sizes.held = double(in_use) + hierarchies + double(ps.deformed.corners.size()) * sizeof(glm::vec3);
    return plan_sizes(sizes, opt, limit, copies);
}

std::uint64_t runtime_excluded(std::uint64_t rss) { return rss > kRuntimeStartBytes ? rss - kRuntimeStartBytes : 0; }

int table_copies(bool checkpoints, bool resuming) { return 1 + (checkpoints ? 1 : 0) + (resuming ? 1 : 0); }

MemoryPlan plan_sizes(const SolveSizes& z, const SolveOptions& opt, std::uint64_t limit, int copies) {
    MemoryPlan plan;
    plan.limit = limit;
    plan.frames = z.frames;
    plan.least_patches = static_cast<std::uint64_t>(std::min(z.patches, 1e18));
    const double P = z.patches, S = double(z.frames);
    // the answers: B, and its standard error where there are chains to estimate it from; a chain
    // part keeps each of its chains' B besides (Solution::chain_radiosity)
    const std::uint64_t chains = chain_count(opt);
    const std::uint64_t solved = std::min(opt.last_chain, chains - 1) + 1 - std::min(opt.first_chain, chains - 1);
    const double answer = (solved > 1 ? kAnswerBytes : kAnswerBytes / 2.0) +
                          (solved > 1 && solved < chains ? double(solved) * kAnswerBytes / 2.0 : 0.0);
    // the chain's end runs on the transfer's threads (at most those of all the frames together)
    const double threads = double(transfer_threads(opt.threads, z.frames));
    const double fixed = z.held + kRuntimeBytes + P * kPatchRecordBytes + P * S * answer * double(copies) +
                         P * kChainEndBytesPerThread * threads;
    const double counters = opt.transfer == TransferRule::Jacobi ? kCounterBytesJacobi : kCounterBytesMultiPath;
    const double per_frame = (P * (counters + kPassSumBytes) + z.rows * kRowBytesPerFrame) * double(copies);
    plan.fixed = static_cast<std::uint64_t>(std::min(fixed, 1e19));
    plan.per_frame = static_cast<std::uint64_t>(std::min(per_frame, 1e19));
    if (double(limit) < fixed + per_frame) return plan;  // group 0: not even one frame
    plan.group = static_cast<int>(std::min(S, std::floor((double(limit) - fixed) / per_frame)));
    return plan;
}

MemoryPlan plan_before_meshing(const Scene& scene, const FrameRange& frames, float patch_size,
                               const SolveOptions& opt, std::uint64_t limit, std::uint64_t in_use,
                               int copies) {
    // (each side of a two-sided surface counted once, no contact cuts, no hierarchy: a lower bound)
    float extent = 0.0f;
    SolveSizes sizes;
    sizes.patches = least_patches(scene, scene.world_matrices(frames.time(frames.first)), patch_size, &extent);
    sizes.frames = least_states(scene, frames, extent);
    sizes.held = double(in_use) + sizes.patches * kPatchSceneBytes;
    return plan_sizes(sizes, opt, limit, copies);
}

std::string gigabytes(std::uint64_t bytes) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f GB", double(bytes) / 1e9);
    return b;
}

void refuse_unless_one_frame_fits(const MemoryPlan& plan, std::size_t patches) {
    if (plan.group > 0) return;
    // (patches 0: a plan made before meshing, of the fewest patches the scene's area allows)
    const std::string what = (patches > 0 ? std::to_string(patches) : "at least " + std::to_string(plan.least_patches)) +
                             " patches x " + std::to_string(plan.frames) + " frames";
    if (plan.fixed >= plan.limit)  // the answers alone, whatever the group
        throw InputError("the answers of " + what + " alone need about " + gigabytes(plan.fixed) + ", over the " +
                         gigabytes(plan.limit) + " limit: solve the frames in parts (--frames A-B), give a larger "
                         "--patch-size, or a higher --memory-limit");
    throw InputError("this solve needs about " + gigabytes(plan.need(1)) + " even one frame at a time (" + what +
                     "), over the " + gigabytes(plan.limit) + " limit: give a larger --patch-size, fewer --frames, "
                     "or a higher --memory-limit");
}

}  // namespace mflm
