// test_memory_plan.cpp — a solve over its memory limit is planned into groups of frames that fit
// (the same answer, under the limit), or refused in seconds when one frame cannot fit; the
// start-up of the commands that need no images or kernels.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"
#include "support/test_scenes.h"

namespace mflm::testing {
namespace {

// 48 frames of the sliding plate cut fine: its counters are most of what a solve of all frames
// together holds.
std::string big_plate(const std::string& d) {
    write_gltf(sliding_plate(48), d + "/scene.gltf");
    return "scene.gltf";
}

TEST(MemoryPlan, OverTheLimitTheFramesAreSolvedInGroupsWithTheSameAnswer) {
    const std::string d = work_dir("memory_groups");
    const std::vector<std::string> common = {"solve", big_plate(d), "--patch-size", "0.012", "--lines", "250k",
                                             "--first-shot", "0.25"};
    auto with = [&](const std::vector<std::string>& more) { return with_args(common, more); };
    const CliRun whole = mflm(with({"-o", "whole.radani"}), d);
    ASSERT_EQ(whole.code, 0) << whole.err;
    EXPECT_EQ(whole.err.find("memory:"), std::string::npos) << whole.err;
    const CliRun planned = mflm(with({"-o", "planned.radani", "--memory-limit", "800M", "--profile", "p.json"}), d);
    ASSERT_EQ(planned.code, 0) << planned.err;
    const auto said = planned.err.find("memory: 48 frames together need about");
    ASSERT_NE(said, std::string::npos) << planned.err;
    EXPECT_NE(planned.err.find("solving in groups of", said), std::string::npos) << planned.err;
    const nlohmann::json profile = nlohmann::json::parse(slurp(d + "/p.json"));
    EXPECT_LE(profile["memory"]["peak_rss_bytes"].get<double>(), 0.8e9);
    // the same answer to the bit: the files are the same bytes
    EXPECT_TRUE(slurp(d + "/planned.radani") == slurp(d + "/whole.radani"));
}

TEST(MemoryPlan, WhenOneFrameCannotFitTheSolveIsRefusedAtOnce) {
    const std::string d = work_dir("memory_refused");
    const CliRun r = mflm({"solve", big_plate(d), "--patch-size", "0.012", "-o", "out.radani", "--memory-limit", "200M"}, d);
    expect_bad_input(r, d, "over the 0.2 GB limit", "--patch-size");
    EXPECT_NE(r.last_line().find("--memory-limit"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("solve:"), std::string::npos) << "refused only once the solve had begun: " << r.err;
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--memory-limit", "lots"}, d), d,
                     "--memory-limit", "");
}

// The image libraries are a module loaded by the commands that read or write images only: stats
// runs without it; render without it says what is missing.
TEST(Startup, OnlyTheCommandsWithImagesLoadTheImageModule) {
    const std::string d = work_dir("startup");
    write_gltf(parallel_squares(1.0f, 0.5f, 1.0f), d + "/scene.gltf");
    ASSERT_EQ(mflm({"solve", "scene.gltf", "-o", "out.radani", "--lines", "20k"}, d).code, 0);
    const std::string without = "MFLM_IMAGE_MODULE=/nonexistent/libmflm_images.so ";
    const CliRun stats = mflm({"stats", "out.radani", "--json"}, d, without);
    EXPECT_EQ(stats.code, 0) << stats.err;
    EXPECT_EQ(mflm({"--version"}, d, without).code, 0);
    const CliRun render = mflm({"render", "out.radani", "-o", "frames"}, d, without);
    EXPECT_EQ(render.code, 2) << render.err;
    EXPECT_NE(render.err.find("libmflm_images.so"), std::string::npos) << render.err;
    EXPECT_EQ(render.err.find("internal error"), std::string::npos) << render.err;
    EXPECT_EQ(mflm({"render", "out.radani", "-o", "frames"}, d).code, 0);
}

}  // namespace
}  // namespace mflm::testing
