// test_cpus.cpp — "every core" is the CPUs this process may use (its affinity mask, its cgroup's
// quota), and the memory plan counts the transfer's threads, not the machine's cores.
#include <gtest/gtest.h>

#include <sched.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "engine/line_plan.h"
#include "engine/memory_plan.h"
#include "util/cpus.h"

using namespace mflm;

TEST(Cpus, ACgroupQuotaIsRoundedUpToWholeCpus) {
    EXPECT_EQ(cpus_of_cpu_max("max 100000"), 0);
    EXPECT_EQ(cpus_of_cpu_max("100000 100000"), 1);
    EXPECT_EQ(cpus_of_cpu_max("50000 100000"), 1);
    EXPECT_EQ(cpus_of_cpu_max("250000 100000"), 3);
    EXPECT_EQ(cpus_of_cpu_max("800000 100000\n"), 8);
    EXPECT_EQ(cpus_of_cpu_max(""), 0);
    EXPECT_EQ(cpus_of_cpu_max("lots 100000"), 0);
    EXPECT_EQ(cpus_of_cpu_max("100000 0"), 0);
}

// A cgroup tree on disk: v2 nested (no quota in the own cgroup, 1.5 CPUs above it: 2), a v1
// cpu,cpuacct hierarchy (3 CPUs), the v1 cpuset one (not a quota) and a line without a path.
TEST(Cpus, TheLowestQuotaOfTheCgroupsAndThoseAboveThemHolds) {
    namespace fs = std::filesystem;
    const fs::path root = fs::temp_directory_path() / ("mflm_cgroups_" + std::to_string(::getpid()));
    fs::remove_all(root);
    auto put = [&](const fs::path& file, const std::string& text) {
        fs::create_directories(file.parent_path());
        std::ofstream(file) << text;
    };
    put(root / "a/b/cpu.max", "max 100000\n");
    put(root / "a/cpu.max", "150000 100000\n");
    put(root / "cpu/job/cpu.cfs_quota_us", "300000\n");
    put(root / "cpu/job/cpu.cfs_period_us", "100000\n");
    put(root / "cpu/cpu.cfs_quota_us", "-1\n");
    put(root / "cpu/cpu.cfs_period_us", "100000\n");
    EXPECT_EQ(cgroup_cpu_quota("0::/a/b\n", root.string()), 2);
    EXPECT_EQ(cgroup_cpu_quota("4:cpu,cpuacct:/job\n3:cpuset:/a\n", root.string()), 3);
    EXPECT_EQ(cgroup_cpu_quota("4:cpuacct,cpu:/job\n0::/a/b\n", root.string()), 2);
    EXPECT_EQ(cgroup_cpu_quota("3:cpuset:/job\n0::/\n", root.string()), 0);
    EXPECT_EQ(cgroup_cpu_quota("0::a\nnonsense\n", root.string()), 0);  // (ends, without a slash)
    fs::remove_all(root);
}

// A thread whose mask holds one CPU (as `taskset -c 0` or a one-CPU Slurm task would give) counts
// one; its mask back, it counts what the process had.
TEST(Cpus, TheAffinityMaskBoundsTheCount) {
    const int before = count_usable_cpus();
    ASSERT_GE(before, 1);
    std::thread([&] {
        cpu_set_t mine;
        CPU_ZERO(&mine);
        ASSERT_EQ(sched_getaffinity(0, sizeof mine, &mine), 0);
        int first = 0;
        while (first < CPU_SETSIZE && !CPU_ISSET(first, &mine)) ++first;
        ASSERT_LT(first, CPU_SETSIZE);
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(first, &one);
        ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
        EXPECT_EQ(count_usable_cpus(), 1);
        ASSERT_EQ(sched_setaffinity(0, sizeof mine, &mine), 0);
        EXPECT_EQ(count_usable_cpus(), before);
    }).join();
    EXPECT_LE(usable_cpus(), int(std::max(1u, std::thread::hardware_concurrency())));
}

TEST(Cpus, TheTransferTakesTheThreadsAskedOrOnePer24FramesOfTheUsableCpus) {
    EXPECT_EQ(transfer_threads(4, 2), 2);     // never more than the frames
    EXPECT_EQ(transfer_threads(3, 180), 3);   // --threads
    EXPECT_EQ(transfer_threads(0, 1), 1);
    EXPECT_EQ(transfer_threads(0, 23), 1);
    EXPECT_EQ(transfer_threads(0, 180), std::min(7, usable_cpus()));
}

// The chain's end holds per-patch columns on each transfer thread: the plan counts --threads of
// them (a 64-core farm node running a 4-CPU task does not plan for 64).
TEST(Cpus, TheMemoryPlanCountsTheTransfersThreads) {
    SolveSizes z;
    z.patches = 1e6;
    z.frames = 180;
    SolveOptions opt;
    auto fixed_with = [&](int threads) {
        opt.threads = threads;
        return double(plan_sizes(z, opt, 0, 1).fixed);
    };
    const double one = fixed_with(1), two = fixed_with(2), eight = fixed_with(8);
    EXPECT_GT(two, one);
    EXPECT_NEAR(eight - one, 7.0 * (two - one), 1e3);
}
