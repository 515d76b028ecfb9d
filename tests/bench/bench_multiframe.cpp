// bench_multiframe.cpp — multi-frame against independent solving on the same lines: times, their
// ratio, time per stage, lines per second and peak memory. Prints figures, asserts nothing.
//   bench_multiframe [SCENE] [--lines N] [--frames K] [--first F] [--device SPEC] [--patch-size L]
//                    [--repeats R] [--multi-only]
// --repeats R: each solve R times, multi-frame and independent alternating, best of R reported
// (the machines are noisy); --multi-only: no independent solves (for profiling).
#include <sys/resource.h>

#include <cstdio>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>

#include "cl/cl_context.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "util/parse.h"

using namespace mflm;

namespace {
double peak_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}
void print(const char* name, const Solution& s, double wall, int frames) {
    std::printf("%-12s %8.2f s  %7.3f s/frame  first shot %6.2f  intersect %7.2f  merge %6.2f  "
                "transfer %7.2f  %6.2f Mlines/s (global lines + first-shot rays)\n",
                name, wall, wall / frames, s.times.first_shot, s.times.intersect, s.times.merge,
                s.times.transfer,
                double(s.counts.lines + s.counts.first_shot_rays * std::uint64_t(s.counts.lines / s.lines)) /
                    wall / 1e6);
}
}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // figures appear as they are measured
    std::string scene_path = std::string(MFLM_SOURCE_DIR) + "/data/test1_room.gltf";
    std::uint64_t lines = 1000000;
    int frames = 60, first = -1;
    float patch_size = 0.0f;
    int repeats = 1;
    bool multi_only = false;
    std::string device;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--lines" && i + 1 < argc) lines = parse_count(argv[++i], "--lines");
        else if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
        else if (a == "--first" && i + 1 < argc) first = std::atoi(argv[++i]);
        else if (a == "--device" && i + 1 < argc) device = argv[++i];
        else if (a == "--patch-size" && i + 1 < argc) patch_size = float(std::atof(argv[++i]));
        else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
        else if (a == "--multi-only") multi_only = true;
        else scene_path = a;
    }
    Scene scene = load_gltf_scene(scene_path);
    FrameRange fr = default_frames(scene, 24.0f);
    if (first >= 0) fr.first = first;
    fr.last = std::min(fr.last, fr.first + frames - 1);
    PatchScene ps = prepare_patch_scene(scene, fr, patch_size);
    ClContext cl(device);
    std::size_t dyn_patches = 0;
    for (auto g : ps.group) dyn_patches += g >= 0;
    double motion_area = 0.0;  // the paper's A_d: the motion volumes' box area
    for (const auto& g : ps.groups) {
        double dx = g.volume_max[0] - g.volume_min[0], dy = g.volume_max[1] - g.volume_min[1],
               dz = g.volume_max[2] - g.volume_min[2];
        motion_area += 2.0 * (dx * dy + dy * dz + dz * dx);
    }
    std::printf("scene %s: %zu input triangles -> %zu polygons, %zu patches (%zu dynamic), "
                "%zu motion groups, A_d/A %.3f, %d frames, %llu lines, device %s\n",
                scene_path.c_str(), ps.meshing.input_triangles, ps.meshing.polygons,
                ps.patch_count(), dyn_patches, ps.groups.size(), motion_area / ps.box_area(),
                fr.count(), static_cast<unsigned long long>(lines), cl.device_name().c_str());

    SolveOptions o;
    o.lines = std::min<std::uint64_t>(lines, 20000);
    solve(cl, ps, o);  // warm-up: kernel builds and first launches

    o.lines = lines;
    Solution multi, indep;
    double t_multi = 1e300, t_indep = 1e300;
    for (int r = 0; r < repeats; ++r) {
        o.independent = false;
        auto t0 = std::chrono::steady_clock::now();
        Solution m = solve(cl, ps, o);
        double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (t < t_multi) t_multi = t, multi = std::move(m);
        if (multi_only) continue;
        o.independent = true;
        t0 = std::chrono::steady_clock::now();
        Solution s = solve(cl, ps, o);
        t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (t < t_indep) t_indep = t, indep = std::move(s);
    }
    if (multi_only) {
        print("multi-frame", multi, t_multi, fr.count());
        return 0;
    }

    double worst = 0;
    for (std::size_t i = 0; i < multi.radiosity.size(); ++i) {
        double a = multi.radiosity[i], b = indep.radiosity[i];
        worst = std::max(worst, std::fabs(a - b) / std::max(1e-6, std::max(std::fabs(a), std::fabs(b))));
    }
    print("multi-frame", multi, t_multi, fr.count());
    print("independent", indep, t_indep, fr.count());
    std::printf("speed-up (independent / multi-frame): %.1fx\n", t_indep / t_multi);
    std::printf("memory traffic of the transfer: %.2f GB/s (multi-frame: 4 float arrays per send "
                "and frame)\n",
                double(multi.counts.sends) * 3 * 4 * 4 / multi.times.transfer / 1e9);
    std::printf("lines crossing a motion volume: %.1f%%; static hits/line %.2f; dynamic hits %llu; "
                "sends %llu; overflow lines %llu\n",
                100.0 * double(multi.counts.motion_volume_lines) / double(lines),
                double(multi.counts.static_hits) / double(lines),
                static_cast<unsigned long long>(multi.counts.dynamic_hits),
                static_cast<unsigned long long>(multi.counts.sends),
                static_cast<unsigned long long>(multi.counts.overflow_lines));
    std::printf("counters %.1f MiB; peak memory %.0f MiB; multi-frame vs independent max relative "
                "difference %.2g\n",
                double(multi.counter_bytes) / 1048576.0, peak_mib(), worst);
    return 0;
}
