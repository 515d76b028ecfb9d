// bench_transfer.cpp — the multi-path transfer on its own: K frames applied together against the
// same K frames applied one at a time, on the same synthetic lines. Prints figures, asserts nothing.
//   bench_transfer [--lines N] [--patches P] [--frames K,K,...] [--repeats R]
// Each line has 1-4 sends between uniformly drawn patches (a furnished room at 1M lines has about
// 2.5 per line), every patch reflects 0.5 and emits; best of R, the two ways alternating (the
// machines are noisy). What it shows: the per-frame cost of a frame added to a multi-frame solve.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "engine/multipath_transfer.h"
#include "util/error.h"
#include "util/parse.h"

using namespace mflm;

namespace {
struct Lines {
    std::vector<Send> sends;
    std::vector<std::uint32_t> offsets{0};
};

// seconds to apply every line to frames [0, k) at once (together) or frame by frame
double transfer_seconds(const Lines& l, std::size_t patches, int k, bool together) {
    MultipathCounters c(patches, k, std::vector<float>(3 * patches, 0.01f),
                        std::vector<float>(3 * patches, 0.5f));
    std::vector<float> scratch;
    const std::size_t n = l.offsets.size() - 1;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < n; ++i) {
        const Send* s = l.sends.data() + l.offsets[i];
        const std::size_t ns = l.offsets[i + 1] - l.offsets[i];
        if (i + 2 < n) {
            const Send* a = l.sends.data() + l.offsets[i + 2];
            c.prefetch(a, l.offsets[i + 3] - l.offsets[i + 2], 0, k);
        }
        if (together) c.apply(s, ns, 0, k, scratch);
        else
            for (int f = 0; f < k; ++f) c.apply(s, ns, f, f + 1, scratch);
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (c.accumulated(0, k - 1, 0) < 0.0f) std::printf("?");  // keeps the work observable
    return t;
}
}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    std::uint64_t lines = 1000000;
    std::size_t patches = 7000;
    std::vector<int> frames{1, 2, 4, 8, 16, 30, 60};
    int repeats = 3;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw UsageError(a + " needs a value");
                return argv[++i];
            };
            if (a == "--lines") lines = parse_count(value(), "--lines");
            else if (a == "--patches") patches = parse_count(value(), "--patches");
            else if (a == "--repeats") repeats = int(parse_count(value(), "--repeats"));
            else if (a == "--frames") {
                frames = parse_int_list(value(), "--frames");
            } else throw UsageError("unknown option " + a);
        }
        if (patches == 0 || lines == 0 || repeats < 1 || frames.empty())
            throw UsageError("--lines, --patches, --repeats and --frames must be positive");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_transfer: %s\n", e.what());
        return 2;
    }
    Lines l;
    std::mt19937 rng(1);
    std::uniform_int_distribution<std::uint32_t> patch(0, std::uint32_t(patches - 1));
    for (std::uint64_t i = 0; i < lines; ++i) {
        const int n = 1 + int(rng() % 4);
        for (int s = 0; s < n; ++s) l.sends.push_back({patch(rng), patch(rng)});
        l.offsets.push_back(static_cast<std::uint32_t>(l.sends.size()));
    }
    std::printf("transfer of %llu lines (%zu sends) over %zu patches, best of %d\n",
                static_cast<unsigned long long>(lines), l.sends.size(), patches, repeats);
    double one = 0.0;
    for (int k : frames) {
        if (k < 1) continue;
        double together = 1e30, apart = 1e30;
        for (int r = 0; r < repeats; ++r) {
            together = std::min(together, transfer_seconds(l, patches, k, true));
            apart = std::min(apart, transfer_seconds(l, patches, k, false));
        }
        if (k == 1) one = together;
        std::printf("%3d frames: together %8.1f ms (%6.2f ms/frame)  one frame at a time %8.1f ms  "
                    "ratio %5.2f", k, 1e3 * together, 1e3 * together / k, 1e3 * apart, apart / together);
        if (one > 0.0 && k > 1)
            std::printf("  each frame beyond the first: %5.1f%% of a one-frame transfer",
                        100.0 * (together - one) / (one * (k - 1)));
        std::printf("\n");
    }
    return 0;
}
