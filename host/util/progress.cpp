// progress.cpp — the stderr progress bar.
#include "util/progress.h"

#include <cstdio>
#include <unistd.h>

namespace mflm {

Progress::Progress(std::string label)
    : label_(std::move(label)), start_(std::chrono::steady_clock::now()),
      tty_(::isatty(STDERR_FILENO) != 0) {}

void Progress::update(double fraction) {
    if (done_) return;
    if (fraction < 0.0) fraction = 0.0;
    if (fraction > 1.0) fraction = 1.0;
    double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double left = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    if (tty_) {
        if (elapsed - last_draw_ < 0.1 && fraction < 1.0) return;
        last_draw_ = elapsed;
        const int width = 30;
        int filled = static_cast<int>(fraction * width);
        std::string bar(static_cast<std::size_t>(filled), '#');
        bar.resize(width, '.');
        std::fprintf(stderr, "\r%s [%s] %5.1f%%  %.0fs left ", label_.c_str(), bar.c_str(),
                     100.0 * fraction, left);
        std::fflush(stderr);
    } else {
        int decile = static_cast<int>(fraction * 10.0);
        if (decile == last_decile_) return;
        last_decile_ = decile;
        std::fprintf(stderr, "%s: %3d%% (%.1fs elapsed, %.0fs left)\n", label_.c_str(),
                     decile * 10, elapsed, left);
    }
}

void Progress::finish() {
    if (done_) return;
    update(1.0);
    done_ = true;
    double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (tty_) std::fprintf(stderr, "\r%s done in %.2fs%40s\n", label_.c_str(), elapsed, "");
}

void Progress::stop() {
    if (done_) return;
    done_ = true;
    if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace mflm
