// test_slurm.cpp — mflm submit on a real one-node Slurm cluster brought up on this machine
// (one_node_cluster.sh: munged, slurmctld, slurmd): submit --wait by frames and by chains gives
// the one-process solve's file byte for byte. Skipped, saying why, when not root or without Slurm.
#include <gtest/gtest.h>

#include <unistd.h>

#include "cli/cli_support.h"
#include "support/test_scenes.h"

namespace mflm::testing {
namespace {

const std::string kCluster = std::string(MFLM_SOURCE_DIR) + "/tests/slurm/one_node_cluster.sh";

class Slurm : public ::testing::Test {
protected:
    void SetUp() override {
        if (::geteuid() != 0) GTEST_SKIP() << "a Slurm cluster needs root (slurmd runs jobs as their user)";
        if (!fs::exists("/usr/sbin/slurmctld") || !fs::exists("/usr/sbin/munged"))
            GTEST_SKIP() << "Slurm is not installed (apt-get install slurm-wlm munge)";
        dir_ = work_dir("slurm_cluster");
        const std::string cmd = "bash " + quote(kCluster) + " start " + quote(dir_) + " > " + quote(dir_ + "/conf.txt") +
                                " 2> " + quote(dir_ + "/start.txt");
        const int st = std::system(cmd.c_str());
        ASSERT_EQ(st, 0) << slurp(dir_ + "/start.txt");
        conf_ = slurp(dir_ + "/conf.txt");
        while (!conf_.empty() && conf_.back() == '\n') conf_.pop_back();
        started_ = true;
    }
    void TearDown() override {
        if (!started_) return;
        const std::string cmd = "bash " + quote(kCluster) + " stop " + quote(dir_) + " >/dev/null 2>&1";
        (void)std::system(cmd.c_str());
    }
    std::string env() const { return "SLURM_CONF=" + quote(conf_) + " "; }
    std::string dir_, conf_;
    bool started_ = false;
};

TEST_F(Slurm, SubmitWaitByFramesAndByChainsGivesTheOneProcessSolve) {
    const std::string d = work_dir("slurm_submit");
    write_gltf(sliding_plate(12), d + "/scene.gltf");
    const std::vector<std::string> opts = {"--lines", "500k", "--error-batches", "4", "--patch-size", "0.25", "--threads", "1"};
    const CliRun whole = mflm(with_args({"solve", "scene.gltf", "-o", "whole.radani"}, opts), d);
    ASSERT_EQ(whole.code, 0) << whole.err;
    for (const char* by : {"frames", "chains"}) {
        const std::string out = std::string("by_") + by + ".radani";
        std::vector<std::string> args = {"submit", "scene.gltf", "-o", out, "--tasks", "3", "--by", by, "--wait"};
        if (by == std::string("frames")) args = with_args(args, {"--render", "frames", "--size", "64x48"});
        // every job's settings go through its #SBATCH lines, quoted: sbatch must take them
        else args = with_args(args, {"--time", "10:00", "--sbatch=--comment=parts of \"a b\" \\ c"});
        const CliRun r = mflm(with_args(args, opts), d, env());
        ASSERT_EQ(r.code, 0) << r.err << "\n" << slurp(d + "/" + out + ".slurm/logs/merge.log");
        EXPECT_NE(r.err.find("array job"), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), by == std::string("frames") ? 3 : 2)
            << "the job ids (array, merge, render): " << r.out;
        EXPECT_TRUE(slurp(d + "/" + out) == slurp(d + "/whole.radani")) << by << ": the merged file differs";
        if (by == std::string("chains")) {  // the array job took the comment as given
            const std::string id = r.out.substr(0, r.out.find('\n'));
            const std::string cmd = env() + "scontrol show job -o " + id + " > " + quote(d + "/job.txt");
            ASSERT_EQ(std::system(cmd.c_str()), 0);
            EXPECT_NE(slurp(d + "/job.txt").find("Comment=parts of \"a b\" \\ c"), std::string::npos) << slurp(d + "/job.txt");
            EXPECT_NE(slurp(d + "/job.txt").find("TimeLimit=00:10:00"), std::string::npos);
        }
        EXPECT_EQ(patch_answer(d, out), patch_answer(d, "whole.radani")) << by;
    }
    // the render array after the merge: its frames are those of one render of the whole file
    ASSERT_EQ(mflm({"render", "whole.radani", "-o", "local", "--size", "64x48"}, d).code, 0);
    for (int f = 0; f < 12; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%04d.png", f);
        ASSERT_TRUE(fs::exists(d + "/frames" + name)) << name;
        EXPECT_TRUE(slurp(d + "/frames" + name) == slurp(d + "/local" + name)) << name;
    }
    // a solve that cannot run: the merge never does, and --wait says so with its exit code
    const CliRun bad = mflm(with_args({"submit", "scene.gltf", "-o", "bad.radani", "--tasks", "2", "--wait",
                                       "--memory-limit", "1M"}, opts), d, env());
    EXPECT_NE(bad.code, 0) << bad.err;
    EXPECT_FALSE(fs::exists(d + "/bad.radani"));
}

}  // namespace
}  // namespace mflm::testing
