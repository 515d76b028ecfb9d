// interrupt.cpp — signal handlers that only set a flag (or end the process with _exit).
#include "util/interrupt.h"

#include <csignal>
#include <unistd.h>

namespace mflm {
namespace {

volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_old_int, g_old_term;

extern "C" void on_signal(int sig) {
    if (g_signal != 0) _exit(130);  // a second signal: the user insists
    g_signal = sig;
}

}  // namespace

InterruptGuard::InterruptGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, &g_old_int);
    sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
    sigaction(SIGINT, &g_old_int, nullptr);
    sigaction(SIGTERM, &g_old_term, nullptr);
}

bool interrupt_requested() { return g_signal != 0; }
int interrupt_signal() { return int(g_signal); }

}  // namespace mflm
