// test_util.h — shared helpers of the tests: a temporary directory, one OpenCL context, and a
// solve of a generated scene.
#pragma once
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <vector>
#include <gtest/gtest.h>
#include <string>
#include <unistd.h>

#include "cl/cl_context.h"
#include "engine/line_batch.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "support/test_scenes.h"

namespace mflm::testing {

inline std::string temp_path(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() / "mflm_tests";
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

// One context for the whole test binary (PoCL builds are cached per context).
inline ClContext& test_cl() {
    static ClContext cl("");
    return cl;
}

// The C++ reference's hits of `line` with motion group g of ps at frame f (the line moved by the
// frame's inverse, from the tables the group reads), sorted along the line.
inline std::vector<MfHit> reference_group_hits(const PatchScene& ps, std::size_t g, const MfLine& line, int f) {
    const MfAffine& inv = ps.tables_of(g).inverse[std::size_t(f)];
    float o[3], d[3];
    mf_apply_affine(&inv, line.o, 1.0f, o);
    mf_apply_affine(&inv, line.d, 0.0f, d);
    std::vector<MfHit> ref;
    reference_all_hits(ps.groups[g].bvh, o, d, ref);
    std::sort(ref.begin(), ref.end(), hit_before);
    return ref;
}

// Written beside and renamed into place: test processes running at once (ctest -j) may write one
// name with the same scene, and a reader must never meet a half-written file.
inline std::string write_temp(const GScene& s, const std::string& name) {
    std::string p = temp_path(name);
    const std::string part = temp_path(std::to_string(getpid()) + ".part." + name);  // (same extension)
    write_gltf(s, part);
    std::filesystem::rename(part, p);
    return p;
}

inline PatchScene prepared(const GScene& s, const std::string& name, float patch_size,
                           int first = -1, int last = -1) {
    Scene scene = load_gltf_scene(write_temp(s, name));
    FrameRange fr = default_frames(scene, 24.0f);
    if (first >= 0) fr.first = first;
    if (last >= 0) fr.last = last;
    return prepare_patch_scene(scene, fr, patch_size);
}

// A solve of `lines` lines (independent: frame by frame), the first shot and the transfer rule given.
inline Solution run_solve(const PatchScene& ps, std::uint64_t lines, bool independent = false, double first_shot = 1.0,
                          TransferRule rule = TransferRule::MultiPath) {
    SolveOptions o;
    o.lines = lines;
    o.independent = independent;
    o.first_shot = first_shot;
    o.transfer = rule;
    return solve(test_cl(), ps, o);
}

// Two solutions equal value by value, relatively (`within`, over a floor of 1e-3).
inline void expect_same_radiosity(const Solution& a, const Solution& b, const std::string& what, double within = 1e-5) {
    ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
    for (std::size_t i = 0; i < a.radiosity.size(); ++i)
        ASSERT_NEAR(a.radiosity[i], b.radiosity[i], within * std::max(1e-3f, std::fabs(b.radiosity[i])))
            << what << ", value " << i;
}

// A solve with `o`, keeping the checkpoints it offers between chains 1 and 2 and inside chain 1
// (four chains or more), to resume from.
struct CheckpointedSolve {
    Solution whole;
    std::vector<SolverCheckpoint> between, inside;
};
inline CheckpointedSolve solve_keeping_checkpoints(const PatchScene& ps, SolveOptions o) {
    CheckpointedSolve out;
    o.at_boundary = [&](const std::function<SolverCheckpoint()>& snapshot) {
        SolverCheckpoint cp = snapshot();
        if (!cp.in_chain && cp.chain == 2 && out.between.empty()) out.between.push_back(cp);
        if (cp.in_chain && cp.chain == 1 && out.inside.empty()) out.inside.push_back(cp);
    };
    out.whole = solve(test_cl(), ps, o);
    return out;
}

// area-weighted mean radiosity of a mesh at frame f (channel c)
inline double mesh_radiosity(const PatchScene& ps, const Solution& sol, const std::string& mesh,
                             int f, int c = 0) {
    for (const auto& m : ps.meshes) {
        if (m.name != mesh) continue;
        double a = 0, s = 0;
        for (std::uint32_t p = m.first; p < m.first + m.count; ++p) {
            a += ps.area[p];
            s += double(ps.area[p]) * double(sol.radiosity_at(f, p, c));
        }
        return s / a;
    }
    return -1.0;
}

}  // namespace mflm::testing
