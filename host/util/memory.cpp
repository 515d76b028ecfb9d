// memory.cpp — peak resident memory from getrusage (Linux reports kilobytes).
#include "util/memory.h"

#include <sys/resource.h>

namespace mflm {

std::uint64_t peak_rss_bytes() {
    struct rusage ru {};
    if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
    return static_cast<std::uint64_t>(ru.ru_maxrss) * 1024u;
}

}  // namespace mflm
