// interrupt.cpp — signal handlers that only set a flag (or end the process with _exit).
#include "util/interrupt.h"

#include <csignal>
#include <cstring>
#include <unistd.h>

namespace mflm {
namespace {

volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_old_int, g_old_term;
char g_partial[4096];                       // a file to remove on a forced exit
volatile std::sig_atomic_t g_partial_set = 0;

extern "C" void on_signal(int sig) {
    if (g_signal != 0) {  // a second signal: the user insists
        if (g_partial_set) unlink(g_partial);  // (async-signal-safe)
        _exit(128 + sig);
    }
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

void remove_on_forced_exit(const std::string& path) {
    g_partial_set = 0;
    if (path.empty() || path.size() >= sizeof g_partial) return;
    std::memcpy(g_partial, path.c_str(), path.size() + 1);
    g_partial_set = 1;
}

bool interrupt_requested() { return g_signal != 0; }
int interrupt_signal() { return int(g_signal); }

}  // namespace mflm
