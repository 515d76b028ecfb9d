// bench_skip.cpp — what skipping repeated frames saves: for a still room under a moving camera,
// an arrow that rests after frame 19 of 60, and a door that slides open late while the arrow
// flies, the solve of every frame as its own (the behaviour before frame states) against the
// solve of the distinct states, same lines: wall time, counter memory, states, and the largest
// difference of any frame's answer; and the door's room without the door (what the door costs,
// at rest over 100 frames: its traversals and visibility lists shared while it rests). Prints
// figures, asserts nothing.
//   bench_skip [--lines N] [--device SPEC]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "cl/cl_context.h"
#include "engine/frame_states.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "support/test_scenes.h"
#include "util/parse.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// The test-1 room with its arrow held still, and a camera walking along the room.
GScene still_room_walked() {
    GScene s = test1_room(60);
    GMesh& arrow = s.meshes.back();
    arrow.key_translations[1] = arrow.key_translations[0];
    GCamera cam;
    cam.name = "walker";
    cam.translation = glm::vec3(1.0f, 4.0f, 1.7f);
    cam.rotation = glm::vec4(0.5f, -0.5f, -0.5f, 0.5f);  // looking down +x
    cam.key_times = {0.0f, 59.0f / 24.0f};
    cam.key_translations = {glm::vec3(1.0f, 4.0f, 1.7f), glm::vec3(8.0f, 4.0f, 1.7f)};
    s.cameras.push_back(cam);
    return s;
}

// The arrow flies over frames 0-19, then rests where it stopped until frame 59.
GScene arrow_at_rest() {
    GScene s = test1_room(60);
    GMesh& arrow = s.meshes.back();
    const glm::vec3 from = arrow.key_translations[0], to = glm::mix(from, arrow.key_translations[1], 0.33f);
    arrow.key_times = {0.0f, 19.0f / 24.0f, 59.0f / 24.0f};
    arrow.key_translations = {from, to, to};
    return s;
}

// The arrow flies all 120 frames; a door in the end wall slides open over frames 100-119.
GScene door_opening_late() {
    GScene s = test1_room(120);
    GMesh door;
    door.name = "door";
    door.material = 2;
    door.box(glm::vec3(9.9f, 3.0f, 0.0f), glm::vec3(9.95f, 4.0f, 2.2f));
    door.key_times = {0.0f, 100.0f / 24.0f, 119.0f / 24.0f};
    door.key_translations = {glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f)};
    s.meshes.push_back(door);
    return s;
}

double seconds_of(ClContext& cl, const PatchScene& ps, const SolveOptions& o, Solution* out) {
    const auto t0 = std::chrono::steady_clock::now();
    *out = solve(cl, ps, o);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(ClContext& cl, const char* name, const GScene& g, const SolveOptions& o) {
    const std::string path = "/tmp/bench_skip_" + std::string(name) + ".gltf";
    write_gltf(g, path);
    const Scene scene = load_gltf_scene(path);
    const PatchScene every = prepare_patch_scene(scene, default_frames(scene, 24.0f), 0.0f);
    PatchScene states = every;
    keep_distinct_states(states);
    FrameRange first = every.frames;
    first.last = first.first;
    const PatchScene one = prepare_patch_scene(scene, first, every.patch_size);
    Solution a, b, c;
    const double ta = seconds_of(cl, every, o, &a), tb = seconds_of(cl, states, o, &b), tc = seconds_of(cl, one, o, &c);
    double worst = 0.0;
    for (int f = 0; f < every.frames.count(); ++f)
        for (std::size_t p = 0; p < every.patch_count(); ++p)
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, double(std::fabs(a.radiosity_at(f, p, ch) - b.radiosity_at(f, p, ch))));
    std::printf("%-14s %6d %7d %9zu  %8.2f s %8.2f s %6.2fx  %8.1f MB %8.1f MB  %8.2f s %6.2fx   %.1e\n", name,
                every.frames.count(), states.state_count(), every.patch_count(), ta, tb, ta / tb,
                double(a.counter_bytes) / 1e6, double(b.counter_bytes) / 1e6, tc, tb / tc, worst);
}

}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    SolveOptions o;
    o.lines = 300000;
    std::string device;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--lines" && i + 1 < argc) o.lines = parse_count(argv[++i], "--lines");
        else if (a == "--device" && i + 1 < argc) device = argv[++i];
    }
    ClContext cl(device);
    std::printf("bench_skip: %llu lines on %s; 'every' solves each frame as its own, 'states' each distinct state once\n",
                static_cast<unsigned long long>(o.lines), cl.device_name().c_str());
    std::printf("%-14s %6s %7s %9s  %10s %10s %7s  %11s %11s  %10s %7s   %s\n", "scene", "frames", "states",
                "patches", "every", "states", "ratio", "counters", "(states)", "one frame", "vs one",
                "max |dB|");
    {  // kernels built and warmed before the first timing
        SolveOptions quick = o;
        quick.lines = 20000;
        Solution w;
        const Scene warm = load_gltf_scene(std::string(MFLM_SOURCE_DIR) + "/data/test1_room.gltf");
        FrameRange f = default_frames(warm, 24.0f);
        f.last = f.first + 1;
        seconds_of(cl, prepare_patch_scene(warm, f, 0.0f), quick, &w);
    }
    run(cl, "still+camera", still_room_walked(), o);
    run(cl, "arrow-at-rest", arrow_at_rest(), o);
    run(cl, "door-late", door_opening_late(), o);
    run(cl, "(no door)", test1_room(120), o);  // what the door adds over the arrow alone
    return 0;
}
