// test_merge.cpp — a solve cut into parts (solve --frames, --chains) and merged back is the
// one-process solve's file byte for byte; merge refuses every inconsistent set of parts (exit 2,
// no output) and --partial writes what is there; submit --dry-run writes scripts that, run by
// hand as Slurm would run them, give the same file, a failed task rerun alone included.
#include <gtest/gtest.h>

#include "cli/cli_support.h"
#include "support/test_scenes.h"

namespace mflm::testing {
namespace {

// 500k lines: 4 chains of 125k; the sliding plate moves over its 12 frames
const std::vector<std::string> kSolve = {"--lines", "500k", "--error-batches", "4", "--patch-size", "0.25"};

std::string parts_dir(const std::string& name) {
    const std::string d = work_dir(name);
    write_gltf(sliding_plate(12), d + "/scene.gltf");
    return d;
}

CliRun solve(const std::string& dir, const std::string& out, const std::vector<std::string>& more = {}) {
    return mflm(with_args(with_args({"solve", "scene.gltf", "-o", out}, kSolve), more), dir);
}

void solve_ok(const std::string& dir, const std::string& out, const std::vector<std::string>& more = {}) {
    const CliRun r = solve(dir, out, more);
    ASSERT_EQ(r.code, 0) << r.err;
}

TEST(Merge, FramePartsChainPartsAndAGridAreTheOneProcessSolve) {
    const std::string d = parts_dir("merge_exact");
    solve_ok(d, "whole.radani");
    const std::string whole = slurp(d + "/whole.radani");
    solve_ok(d, "f0.radani", {"--frames", "0-3"});
    solve_ok(d, "f1.radani", {"--frames", "4-11"});
    solve_ok(d, "c0.radani", {"--chains", "0-0"});
    solve_ok(d, "c1.radani", {"--chains", "1-3"});
    for (const char* f : {"0-5", "6-11"})
        for (const char* c : {"0-2", "3-3"})
            solve_ok(d, std::string("g") + f + "_" + c + ".radani", {"--frames", f, "--chains", c});
    const std::vector<std::vector<std::string>> sets = {
        {"f1.radani", "f0.radani"},  // (in any order)
        {"c1.radani", "c0.radani"},
        {"g6-11_3-3.radani", "g0-5_0-2.radani", "g6-11_0-2.radani", "g0-5_3-3.radani"}};
    for (const auto& parts : sets) {
        const CliRun r = mflm(with_args(with_args({"merge"}, parts), {"-o", "merged.radani"}), d);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_NE(r.last_line().find("12 frames (0-11), 4 chains"), std::string::npos) << r.last_line();
        EXPECT_EQ(patch_answer(d, "merged.radani"), patch_answer(d, "whole.radani")) << parts[0];
        EXPECT_TRUE(slurp(d + "/merged.radani") == whole) << parts[0] << ": the file differs from the one-process one";
    }
    // a chain part is itself an animation: its chains' mean and their spread
    const CliRun stats = mflm({"stats", "c1.radani", "--json"}, d);
    EXPECT_NE(stats.out.find("\"error_batches\":3"), std::string::npos) << stats.out;
}

// A skinned arrow bending as it flies: a deforming mesh is a group per frame, its patches
// placed by one; parts starting past its first frame merge to the one-process file all the same.
TEST(Merge, FramePartsOfASkinnedMeshAreTheOneProcessSolve) {
    const std::string d = work_dir("merge_skinned");
    write_gltf(test1_room_skinned(12), d + "/scene.gltf");
    const std::vector<std::string> opts = {"--lines", "300k", "--patch-size", "1"};
    ASSERT_EQ(mflm(with_args({"solve", "scene.gltf", "-o", "whole.radani"}, opts), d).code, 0);
    for (const char* f : {"0-4", "5-8", "9-11"})
        ASSERT_EQ(mflm(with_args({"solve", "scene.gltf", "-o", std::string("f") + f + ".radani", "--frames", f}, opts), d).code, 0);
    const CliRun r = mflm({"merge", "f5-8.radani", "f9-11.radani", "f0-4.radani", "-o", "merged.radani"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(slurp(d + "/merged.radani") == slurp(d + "/whole.radani"));
    EXPECT_EQ(patch_answer(d, "merged.radani"), patch_answer(d, "whole.radani"));
}

// Frames past the animation's end hold its last pose: parts asking for them merge as the solve of
// the same frames does, and merge takes them without being told the frames.
TEST(Merge, FramesPastTheAnimationsEndMergeAsTheirSolve) {
    const std::string d = parts_dir("merge_past_end");
    solve_ok(d, "whole.radani", {"--frames", "0-15"});
    solve_ok(d, "a.radani", {"--frames", "0-7"});
    solve_ok(d, "b.radani", {"--frames", "8-15"});
    const CliRun r = mflm({"merge", "a.radani", "b.radani", "-o", "merged.radani"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(slurp(d + "/merged.radani") == slurp(d + "/whole.radani"));
}

TEST(Merge, RefusesInconsistentPartsAndWritesNothing) {
    const std::string d = parts_dir("merge_refusals");
    // the parts are named scene_* so the bad-input check looks past them
    solve_ok(d, "scene_f0.radani", {"--frames", "0-5"});
    solve_ok(d, "scene_f1.radani", {"--frames", "6-11"});
    solve_ok(d, "scene_f4.radani", {"--frames", "4-11"});
    solve_ok(d, "scene_c0.radani", {"--chains", "0-1"});
    solve_ok(d, "scene_c1.radani", {"--chains", "1-3"});
    solve_ok(d, "scene_c3.radani", {"--chains", "3-3"});
    ASSERT_EQ(mflm({"solve", "scene.gltf", "-o", "scene_lines.radani", "--frames", "6-11", "--lines", "400k",
                    "--error-batches", "4", "--patch-size", "0.25"}, d).code, 0);
    write_gltf(sliding_plate(13), d + "/scene_other.gltf");
    ASSERT_EQ(mflm(with_args({"solve", "scene_other.gltf", "-o", "scene_o.radani", "--frames", "6-11"}, kSolve), d).code, 0);
    write_text(d + "/scene_junk.radani", "not a radani at all");
    auto merge = [&](const std::vector<std::string>& parts) {
        return mflm(with_args(with_args({"merge"}, parts), {"-o", "out.radani"}), d);
    };
    expect_bad_input(merge({"scene_f0.radani", "scene_lines.radani"}), d, "scene_lines.radani", "other options");
    expect_bad_input(merge({"scene_f0.radani", "scene_o.radani"}), d, "scene_o.radani", "another scene");
    expect_bad_input(merge({"scene_f0.radani", "scene_f4.radani"}), d, "scene_f4.radani", "overlap");
    expect_bad_input(merge({"scene_c0.radani", "scene_c1.radani"}), d, "scene_c1.radani", "overlap");
    expect_bad_input(merge({"scene_f0.radani", "scene_c0.radani"}), d, "scene_c0.radani", "overlap");
    expect_bad_input(merge({"scene_f0.radani"}), d, "frames 6-11", "missing");
    expect_bad_input(merge({"scene_c0.radani", "scene_c3.radani"}), d, "chain 2 of frames 0-11", "missing");
    expect_bad_input(merge({"scene_f0.radani", "scene_junk.radani"}), d, "scene_junk.radani", "not a .radani");
    expect_bad_input(merge({"scene_f1.radani"}), d, "frames 0-5", "--partial");  // (the way out, named)
    // a solve asked for chains its lines do not make: refused before any work
    expect_bad_input(solve(d, "out.radani", {"--chains", "3-4"}), d, "--chains 3-4", "make 4 chains");
}

TEST(Merge, PartialWritesWhatIsThereAndSaysWhatIsMissing) {
    const std::string d = parts_dir("merge_partial");
    solve_ok(d, "f0.radani", {"--frames", "0-5", "--chains", "0-1"});
    solve_ok(d, "f0c.radani", {"--frames", "0-5", "--chains", "3-3"});
    const CliRun r = mflm({"merge", "f0c.radani", "f0.radani", "-o", "out.radani", "--partial"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("missing frames 6-11"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("missing chain 2 of frames 0-5"), std::string::npos) << r.err;
    const std::string stats = mflm({"stats", "out.radani", "--json"}, d).out;
    EXPECT_NE(stats.find("\"error_batches\":3"), std::string::npos) << stats;
    EXPECT_NE(stats.find("\"frame\":5"), std::string::npos);
    EXPECT_EQ(stats.find("\"frame\":6"), std::string::npos);
    // a merge short of chains is an answer of its own: merged with the missing chain it would
    // count its chains again, so that is refused (merge every part again instead)
    solve_ok(d, "f0c2.radani", {"--frames", "0-5", "--chains", "2-2"});
    const CliRun again = mflm({"merge", "out.radani", "f0c2.radani", "-o", "again.radani", "--frames", "0-5"}, d);
    EXPECT_EQ(again.code, 2) << again.err;
    EXPECT_NE(again.last_line().find("a --partial merge of 3 of its 4 chains"), std::string::npos) << again.err;
    // frames missing between parts: one animation cannot hold the gap
    solve_ok(d, "f9.radani", {"--frames", "9-11"});
    solve_ok(d, "f0all.radani", {"--frames", "0-5"});
    const CliRun gap = mflm({"merge", "f0all.radani", "f9.radani", "-o", "gap.radani", "--partial"}, d);
    EXPECT_EQ(gap.code, 2);
    EXPECT_NE(gap.last_line().find("frames 6-8 are missing between the parts"), std::string::npos) << gap.err;
    EXPECT_FALSE(fs::exists(d + "/gap.radani"));
}

// Runs a script of the job as Slurm would: in the job's environment, task `task` of its array.
int run_task(const std::string& script, int task) {
    const std::string cmd = "SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " + quote(script) + " >/dev/null 2>&1";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

TEST(Submit, DryRunScriptsRunByHandGiveTheOneProcessSolve) {
    const std::string d = parts_dir("submit_dry");
    solve_ok(d, "whole.radani");
    for (const char* by : {"frames", "chains"}) {
        const CliRun r = mflm(with_args({"submit", "scene.gltf", "-o", "out.radani", "--tasks", "3", "--by", by,
                                         "--dry-run", "--partition", "p1", "--time", "1:00:00", "--sbatch=--mem=1G"},
                                        kSolve),
                              d);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_NE(r.out.find("sbatch' --parsable --array=0-2 '"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("--dependency=afterok:<array job id>"), std::string::npos) << r.out;
        const std::string job = d + "/out.radani.slurm";
        const std::string task = slurp(job + "/task.sh");
        // every job's settings are in its script, so a task run again alone has them too
        for (const std::string& script : {task, slurp(job + "/merge.sh")})
            for (const char* line : {"#SBATCH --partition=\"p1\"", "#SBATCH --time=\"1:00:00\"", "#SBATCH --mem=\"1G\""})
                EXPECT_NE(script.find(line), std::string::npos) << line << " in\n" << script;
        EXPECT_NE(task.find(std::string(by == std::string("frames") ? "--frames 8-11" : "--chains 3-3")), std::string::npos)
            << task;
        EXPECT_NE(slurp(job + "/README").find("sbatch --dependency=afterok:$(sbatch --parsable --array=K task.sh) merge.sh"),
                  std::string::npos);
        // tasks 0 and 2 done, 1 failed (never ran): the merge says what is missing; task 1 rerun
        // alone, then the merge, completes the solve
        EXPECT_EQ(run_task(job + "/task.sh", 0), 0) << by;
        EXPECT_EQ(run_task(job + "/task.sh", 2), 0) << by;
        EXPECT_EQ(run_task(job + "/task.sh", 7), 2) << "a task outside the array";
        EXPECT_EQ(run_task(job + "/merge.sh", 0), 2) << by;
        EXPECT_FALSE(fs::exists(d + "/out.radani"));
        EXPECT_EQ(run_task(job + "/task.sh", 1), 0) << by;
        EXPECT_EQ(run_task(job + "/merge.sh", 0), 0) << by;
        EXPECT_TRUE(slurp(d + "/out.radani") == slurp(d + "/whole.radani")) << by;
        fs::remove(d + "/out.radani");
    }
}

// Frames asked for, split by frames: each task solves its own of them, the merge covers them all.
TEST(Submit, SomeFramesByFramesGiveTheirOneProcessSolve) {
    const std::string d = parts_dir("submit_frames");
    solve_ok(d, "whole.radani", {"--frames", "2-9"});
    const CliRun r = mflm(with_args({"submit", "scene.gltf", "-o", "out.radani", "--tasks", "2", "--frames", "2-9",
                                     "--dry-run"}, kSolve), d);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string job = d + "/out.radani.slurm";
    EXPECT_NE(slurp(job + "/task.sh").find("--frames 6-9"), std::string::npos);
    EXPECT_EQ(run_task(job + "/task.sh", 0), 0);
    EXPECT_EQ(run_task(job + "/task.sh", 1), 0);
    EXPECT_EQ(run_task(job + "/merge.sh", 0), 0);
    EXPECT_TRUE(slurp(d + "/out.radani") == slurp(d + "/whole.radani"));
}

TEST(Submit, RefusesWithoutSbatchAndBeyondTheSolvesParts) {
    const std::string d = parts_dir("submit_refusals");
    const std::string no_path = "PATH=" + quote(d + "/empty") + " ";
    const std::vector<std::string> base = with_args({"submit", "scene.gltf", "-o", "out.radani"}, kSolve);
    CliRun r = mflm(with_args(base, {"--tasks", "2"}), d, no_path);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.last_line().find("sbatch is not on the PATH"), std::string::npos) << r.err;
    r = mflm(with_args(base, {"--tasks", "5", "--by", "chains", "--dry-run"}), d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.last_line().find("make 4 chains"), std::string::npos) << r.err;
    r = mflm(with_args(base, {"--tasks", "13", "--dry-run"}), d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.last_line().find("has 12 frames"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mflm::testing
