// test_identity.cpp — frame f of a multi-frame solve equals an independent solve of frame f with
// the same lines; results do not depend on threads or batch size.
#include <gtest/gtest.h>

#include "io/checkpoint.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {
double max_rel_diff(const Solution& a, const Solution& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.radiosity.size(); ++i) {
        double x = a.radiosity[i], y = b.radiosity[i];
        double d = std::fabs(x - y) / std::max(1e-6, std::max(std::fabs(x), std::fabs(y)));
        worst = std::max(worst, d);
    }
    return worst;
}
}  // namespace

TEST(Identity, MultiFrameEqualsIndependent) {
    PatchScene ps = prepared(test1_room(10), "i_room.gltf", 0.6f);
    SolveOptions o;
    o.lines = 60000;
    o.batch = 16384;
    Solution multi = solve(test_cl(), ps, o);
    o.independent = true;
    Solution indep = solve(test_cl(), ps, o);
    ASSERT_EQ(multi.radiosity.size(), indep.radiosity.size());
    EXPECT_LE(max_rel_diff(multi, indep), 1e-5);
    EXPECT_GT(multi.counts.dynamic_hits, 0u);
}

TEST(Identity, ThreadsAndBatchSizeDoNotChangeTheResult) {
    PatchScene ps = prepared(sliding_plate(8), "i_slide.gltf", 0.25f);
    SolveOptions o;
    o.lines = 50000;
    o.threads = 1;
    o.batch = 50000;
    Solution a = solve(test_cl(), ps, o);
    o.threads = 3;
    o.batch = 7001;
    Solution b = solve(test_cl(), ps, o);
    EXPECT_EQ(a.radiosity, b.radiosity);
}

// The same under Jacobi, whose first pass counts every patch's crossings per frame: the threads
// owning other frames count into one table (once allocated by each as it first counted, a race).
TEST(Identity, ThreadsDoNotChangeTheJacobiResult) {
    // (data/test3_cubes_5.gltf, 60 frames of five moving cubes: the race showed there at 2 threads)
    const Scene scene = load_gltf_scene(std::string(MFLM_DATA_DIR) + "/test3_cubes_5.gltf");
    const PatchScene ps = prepare_patch_scene(scene, default_frames(scene, 24.0f), 0.0f);
    SolveOptions o;
    o.lines = 200000;
    o.transfer = TransferRule::Jacobi;
    o.threads = 1;
    const Solution a = solve(test_cl(), ps, o);
    for (int run = 0; run < 2; ++run) {
        o.threads = 2;
        const Solution b = solve(test_cl(), ps, o);
        EXPECT_EQ(a.radiosity, b.radiosity) << "run " << run;
    }
}

TEST(Identity, SeedsGiveDifferentButConsistentAnswers) {
    PatchScene ps = prepared(parallel_squares(1.0f, 0.5f, 1.0f), "i_seed.gltf", 0.5f);
    SolveOptions o;
    o.lines = 100000;
    o.seed = 1;
    Solution a = solve(test_cl(), ps, o);
    o.seed = 2;
    Solution b = solve(test_cl(), ps, o);
    EXPECT_NE(a.radiosity, b.radiosity);
    double ra = mesh_radiosity(ps, a, "receiver", 0), rb = mesh_radiosity(ps, b, "receiver", 0);
    EXPECT_NEAR(ra / rb, 1.0, 0.05);
}

// Groups of frames solved in turn with the same lines equal the one-pass solve exactly: lighting
// cannot jump at a group boundary.
TEST(Identity, GroupsEqualTheOnePassSolve) {
    PatchScene ps = prepared(sliding_plate(10), "i_groups.gltf", 0.25f);
    SolveOptions o;
    o.lines = 40000;
    Solution whole = solve(test_cl(), ps, o);
    o.group = 3;  // groups 0-2, 3-5, 6-8, 9
    Solution grouped = solve(test_cl(), ps, o);
    EXPECT_LE(max_rel_diff(whole, grouped), 1e-5);
    const int knee = estimate_group_knee(test_cl(), ps, o);
    EXPECT_GE(knee, 1);
    EXPECT_LE(knee, ps.frames.count());
}

// A solve resumed from a checkpoint taken between two chains (which carry nothing from one to
// the next: no counters saved), or inside a chain, ends bit for bit as the uninterrupted one;
// both go through the checkpoint file.
TEST(Identity, ResumingBetweenOrInsideChainsGivesTheUninterruptedResult) {
    PatchScene ps = prepared(sliding_plate(6), "i_resume.gltf", 0.25f);
    SolveOptions o;
    o.lines = 500000;  // four chains of 125k
    o.error_batches = 4;
    const auto [whole, between, inside] = solve_keeping_checkpoints(ps, o);
    ASSERT_EQ(between.size(), 1u);
    ASSERT_EQ(inside.size(), 1u);
    EXPECT_TRUE(between[0].counters.receivers.empty());
    for (const SolverCheckpoint* cp : {&between[0], &inside[0]}) {
        Checkpoint file;
        file.state = *cp;
        const std::string path = temp_path("i_resume.partial");
        write_checkpoint(file, path);
        const Checkpoint back = read_checkpoint(path);
        o.resume = &back.state;
        const Solution resumed = solve(test_cl(), ps, o);
        EXPECT_EQ(resumed.radiosity, whole.radiosity) << (cp->in_chain ? "inside" : "between");
    }
}

// The same on the test-1 rooms of data/ (the arrow moving rigidly, and skinned, bending as it
// flies), where patches crossed once in a chain draw their chain-end receivers: a receiver drawn
// for a frame that needs none was carried into the next chain, and frame f solved among others
// differed from frame f alone (up to 37% on dark patches at 100k lines).
TEST(Identity, MultiFrameEqualsIndependentOnTheTestOneRooms) {
    for (const char* name : {"test1_room.gltf", "test1_room_skinned.gltf"}) {
        const Scene scene = load_gltf_scene(std::string(MFLM_DATA_DIR) + "/" + name);
        FrameRange frames = default_frames(scene, 24.0f);
        frames.last = 11;
        const PatchScene ps = prepare_patch_scene(scene, frames, 0.0f);
        SolveOptions o;
        o.lines = 100000;
        const Solution together = solve(test_cl(), ps, o);
        o.independent = true;
        const Solution apart = solve(test_cl(), ps, o);
        ASSERT_EQ(together.radiosity.size(), apart.radiosity.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < together.radiosity.size(); ++i)
            differ += std::fabs(together.radiosity[i] - apart.radiosity[i]) >
                      1e-5f * std::max(1e-3f, std::fabs(apart.radiosity[i]));
        EXPECT_EQ(differ, 0u) << name;
    }
}
