// interrupt.h — SIGINT and SIGTERM during a solve: the first asks the solve to checkpoint and
// stop at its next boundary (a batch of lines away); a second ends the process at once (exit 130).
#pragma once

namespace mflm {

// Installs the handlers; while the returned guard lives, a signal is deferred to the solve.
class InterruptGuard {
public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// A signal arrived since the guard was made.
bool interrupt_requested();
// Its number (SIGINT, SIGTERM), 0 when none.
int interrupt_signal();

}  // namespace mflm
