// cpus.cpp — the affinity mask counted, and the cgroup CPU quotas above this process read.
#include "util/cpus.h"

#include "util/cgroups.h"

#include <sched.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

namespace mflm {
namespace {

// The CPUs a quota of `quota` microseconds a `period` allows, rounded up (0: no quota).
int cpus_of_quota(long long quota, long long period) {
    if (quota <= 0 || period <= 0) return 0;
    return int(std::min<long long>((quota + period - 1) / period, 1 << 20));
}

long long number_in(const std::string& path) {
    std::ifstream in(path);
    long long v = 0;
    return in >> v ? v : 0;
}

}  // namespace

int cpus_of_cpu_max(const std::string& line) {
    std::istringstream in(line);
    std::string quota;
    long long period = 0;
    if (!(in >> quota >> period) || quota == "max") return 0;
    try {
        return cpus_of_quota(std::stoll(quota), period);
    } catch (const std::exception&) {
        return 0;
    }
}

int cgroup_cpu_quota(const std::string& self_cgroup, const std::string& root) {
    int least = 0;
    auto take = [&](int c) {
        if (c > 0 && (least == 0 || c < least)) least = c;
    };
    for_each_cgroup_dir("cpu", self_cgroup, root, [&](const std::string& dir) {
        std::ifstream in(dir + "/cpu.max");  // v2
        std::string text;
        if (std::getline(in, text)) take(cpus_of_cpu_max(text));
        take(cpus_of_quota(number_in(dir + "/cpu.cfs_quota_us"), number_in(dir + "/cpu.cfs_period_us")));  // v1
    });
    return least;
}

int count_usable_cpus() {
    int n = 0;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) n = CPU_COUNT(&set);
    if (n <= 0) n = int(std::thread::hardware_concurrency());
    const int quota = cgroup_cpu_quota(self_cgroup(), "/sys/fs/cgroup");
    if (quota > 0) n = std::min(n, quota);
    return std::max(1, n);
}

int usable_cpus() {
    static const int n = count_usable_cpus();
    return n;
}

}  // namespace mflm
