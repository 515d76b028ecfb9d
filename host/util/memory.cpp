// memory.cpp — peak resident memory from getrusage (Linux reports kilobytes), the current from
// /proc/self/statm, the cgroup's limit from /sys/fs/cgroup.
#include "util/memory.h"

#include "util/cgroups.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>

namespace mflm {

std::uint64_t peak_rss_bytes() {
    struct rusage ru {};
    if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
    return static_cast<std::uint64_t>(ru.ru_maxrss) * 1024u;
}

std::uint64_t physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : 0;
}

std::uint64_t current_rss_bytes() {
    std::ifstream in("/proc/self/statm");
    std::uint64_t size = 0, resident = 0;
    if (!(in >> size >> resident)) return 0;
    const long page = sysconf(_SC_PAGE_SIZE);
    return page > 0 ? resident * std::uint64_t(page) : 0;
}

namespace {

// A cgroup limit file's number; 0 for "max", none, or v1's huge "no limit".
std::uint64_t limit_in(const std::string& path) {
    std::ifstream in(path);
    std::string v;
    if (!(in >> v) || v == "max") return 0;
    try {
        const unsigned long long b = std::stoull(v);
        return b > 0 && b < (1ull << 60) ? b : 0;
    } catch (const std::exception&) {
        return 0;
    }
}

}  // namespace

std::uint64_t cgroup_memory_limit_bytes() {
    // the lowest limit of this process's cgroups and every one above them
    std::uint64_t least = 0;
    auto take = [&](std::uint64_t b) {
        if (b > 0 && (least == 0 || b < least)) least = b;
    };
    for_each_cgroup_dir("memory", [&](const std::string& dir) {
        take(limit_in(dir + "/memory.max"));  // v2
        take(limit_in(dir + "/memory.high"));
        take(limit_in(dir + "/memory.limit_in_bytes"));  // v1
    });
    return least;
}

std::uint64_t default_memory_limit_bytes() {
    // (a cgroup's limit is a hard wall, the page cache inside it: 90% of it)
    const std::uint64_t physical = physical_memory_bytes() / 10 * 8, cgroup = cgroup_memory_limit_bytes() / 10 * 9;
    if (physical == 0) return cgroup;
    return cgroup > 0 ? std::min(physical, cgroup) : physical;
}

}  // namespace mflm
