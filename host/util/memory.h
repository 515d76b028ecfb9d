// memory.h — the process's peak resident memory, for reports and the stress tests.
#pragma once
#include <cstdint>

namespace mflm {

// Peak resident set size of this process so far, in bytes (0 where unknown).
std::uint64_t peak_rss_bytes();
// The machine's physical memory in bytes (0 where unknown).
std::uint64_t physical_memory_bytes();

}  // namespace mflm
