// cpus.h — the CPUs this process may run on: its affinity mask, capped by its cgroups' CPU quota.
#pragma once
#include <string>

namespace mflm {

// The CPUs this process may use (counted once, then kept): those of its affinity mask (a Slurm
// task's or `taskset`'s), no more than its cgroups' CPU quota allows (a container's
// `--cpus`); at least 1. What "every core" means for the thread counts.
int usable_cpus();
// The same, counted now.
int count_usable_cpus();
// The CPUs a cgroup v2 `cpu.max` line allows ("max 100000": no quota, 0; "250000 100000": 3,
// rounded up); 0 for a line it cannot read.
int cpus_of_cpu_max(const std::string& line);
// The lowest CPU quota, in CPUs rounded up, of the cgroups `self_cgroup` (a /proc/self/cgroup's
// text) names under a cgroup file system at `root`, and those above them (v2 cpu.max, v1
// cpu.cfs_quota_us over cpu.cfs_period_us); 0 when none.
int cgroup_cpu_quota(const std::string& self_cgroup, const std::string& root);

}  // namespace mflm
