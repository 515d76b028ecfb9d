// huge_pages.h — the solver's big tables on transparent huge pages: where the kernel gives them
// only on request (THP "madvise", Debian's default), glibc's malloc asks for them when its
// glibc.malloc.hugetlb tunable is 1 — a tunable read once, when the process starts.
#pragma once

namespace mflm {

// Starts this program again (execv of /proc/self/exe, the same arguments) with
// glibc.malloc.hugetlb=1 added to GLIBC_TUNABLES, unless it is already there, the kernel gives
// huge pages to everyone or no one, MFLM_NO_HUGE_PAGES is set, or the process runs under a tool
// that preloads itself (valgrind). Returns only when it did not (or the exec failed).
void restart_with_huge_pages(char** argv);

}  // namespace mflm
