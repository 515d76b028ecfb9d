// memory.h — the process's resident memory, the machine's and the cgroup's limits.
#pragma once
#include <cstdint>

namespace mflm {

// Peak resident set size of this process so far, in bytes (0 where unknown).
std::uint64_t peak_rss_bytes();
// The machine's physical memory in bytes (0 where unknown).
std::uint64_t physical_memory_bytes();
// Resident set size of this process now, in bytes (0 where unknown).
std::uint64_t current_rss_bytes();
// The lowest memory limit of this process's cgroups and those above them (v2 memory.max and
// memory.high, or v1 limit_in_bytes); 0 when none.
std::uint64_t cgroup_memory_limit_bytes();
// What a solve may use by default: 80% of physical memory, or 90% of the cgroup's limit when lower.
std::uint64_t default_memory_limit_bytes();

}  // namespace mflm
