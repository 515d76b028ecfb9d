// interrupt.h — SIGINT and SIGTERM during a solve: the first asks the solve to checkpoint and
// stop at its next boundary (a batch of lines away); a second ends the process at once (exit 128 + its number).
#pragma once
#include <string>

namespace mflm {

// Installs the handlers; while the returned guard lives, a signal is deferred to the solve.
class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// A file the second signal's immediate exit removes first (a temporary being written: nothing
// half-written is left behind); "" forgets it.
void remove_on_forced_exit(const std::string& path);

// A signal arrived since the guard was made.
bool interrupt_requested();
// Its number (SIGINT, SIGTERM), 0 when none.
int interrupt_signal();

}  // namespace mflm
