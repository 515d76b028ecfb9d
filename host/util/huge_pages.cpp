// huge_pages.cpp — the once-only restart with glibc's malloc.hugetlb tunable (huge_pages.h).
// Measured (docs/benchmarks.md): the kernel's page faults were a quarter of a 60-frame solve's
// fixed cost; with huge pages the test-1 room's 300k-line solve takes 0.90x the time.
#include "util/huge_pages.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>

namespace mflm {

void restart_with_huge_pages(char** argv) {
    constexpr const char* kTunable = "glibc.malloc.hugetlb=1";
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (std::getenv("MFLM_NO_HUGE_PAGES") || (tunables && std::strstr(tunables, "glibc.malloc.hugetlb"))) return;
    const char* preload = std::getenv("LD_PRELOAD");
    if (preload && *preload) return;  // a tool (valgrind, a profiler) sits in this process: leave it
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    if (!std::getline(mode, line) || line.find("[madvise]") == std::string::npos) return;
    const std::string value = tunables && *tunables ? std::string(tunables) + ":" + kTunable : std::string(kTunable);
    if (::setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
    ::execv("/proc/self/exe", argv);
    ::unsetenv("GLIBC_TUNABLES");  // the exec failed: go on as we are
    if (tunables) ::setenv("GLIBC_TUNABLES", tunables, 1);
}

}  // namespace mflm
