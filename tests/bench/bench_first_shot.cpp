// bench_first_shot.cpp — the first shot's rays (cosine rays from the static emitters' patches, by
// power) through our given-ray kernel against Embree 3's closest hit on the same rays and
// triangles, on T threads: rays/s and their ratio, and how many wide nodes a ray enters. Prints
// figures, asserts nothing. Built only when libembree-dev is installed.
//   bench_first_shot [SCENE...] [--rays N] [--threads T] [--device SPEC] [--repeats R]
//                    [--patch-size L]
// The patches are cut as a solve cuts them (default patch size, or L); the rays are made on the
// host beforehand for both and shot in batches of 65,536 as the solve shoots them. The static
// scene at frame 0 only: moving objects and punctual lights are left out.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "cl/cl_context.h"
#include "embree_scene.h"
#include "accel/bvh.h"
#include "engine/first_shot.h"
#include "engine/line_batch.h"
#include "engine/patch_rays.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "util/clock.h"
#include "util/parse.h"

using namespace mflm;

namespace {

// N cosine rays from the static emitting patches, each patch's share by its power (channels
// summed), and each ray's source patch.
void make_rays(const PatchScene& ps, std::uint64_t n, std::vector<MfLine>& rays, std::vector<std::uint32_t>& from) {
    const std::vector<std::uint8_t> emitters = first_shot_emitters(ps);
    std::vector<std::uint32_t> patches;
    std::vector<double> power;
    double total = 0.0;
    for (std::size_t p = 0; p < emitters.size(); ++p) {
        if (!emitters[p]) continue;
        const glm::vec3 e = ps.emission[p];
        patches.push_back(static_cast<std::uint32_t>(p));
        power.push_back(double(ps.area[p]) * double(e.x + e.y + e.z));
        total += power.back();
    }
    if (patches.empty()) throw std::runtime_error("the scene has no static emitting patch");
    const float reach = 2.0f * ps.radius;
    std::uint64_t index = 0;
    for (std::size_t s = 0; s < patches.size(); ++s) {
        const auto k = static_cast<std::uint64_t>(std::llround(double(n) * power[s] / total));
        for (std::uint64_t r = 0; r < k; ++r, ++index) {
            MfRandom rng;
            mf_random_init(&rng, index, 1u, 1u, 0u);
            rays.push_back(cosine_ray(ps, patches[s], rng, reach));
            from.push_back(patches[s]);
        }
    }
}

// Wide nodes whose box the ray enters before t_hit (each of its ancestors too), and the
// triangles of the leaves it enters by then: what any traversal of this hierarchy must visit to
// know nothing lies nearer than t_hit.
void count_must_visit(const std::vector<MfWideNode>& wide, const MfLine& ray, float t_hit, std::uint64_t* nodes,
                      std::uint64_t* tests) {
    const float inv_d[3] = {1.0f / ray.d[0], 1.0f / ray.d[1], 1.0f / ray.d[2]};
    std::vector<std::uint32_t> stack{0u};
    while (!stack.empty()) {
        const MfWideNode& nd = wide[stack.back()];
        stack.pop_back();
        ++*nodes;
        for (int k = 0; k < MF_WIDTH; ++k) {
            if (nd.child[k] == MF_NO_CHILD) continue;
            const float lo[3] = {nd.lo_x[k], nd.lo_y[k], nd.lo_z[k]};
            const float hi[3] = {nd.hi_x[k], nd.hi_y[k], nd.hi_z[k]};
            if (!mf_line_part_meets_node(ray.o, inv_d, lo, hi, t_hit)) continue;
            if (nd.count[k] == 0) stack.push_back(nd.child[k]);
            else *tests += nd.count[k];
        }
    }
}

void bench(const std::string& path, std::uint64_t n_rays, int threads, ClContext& cl, int repeats,
           float patch_size) {
    Scene scene = load_gltf_scene(path);
    PatchScene ps = prepare_patch_scene(scene, default_frames(scene, 24.0f),
                                        patch_size > 0.0f ? patch_size : default_patch_size(scene));
    ps.frames.last = ps.frames.first;  // the static scene at frame 0
    std::vector<MfLine> rays;
    std::vector<std::uint32_t> from;
    make_rays(ps, n_rays, rays, from);
    const std::size_t n = rays.size();
    std::printf("\n%s: %zu triangles, %zu patches, %zu rays from emitters, %d threads\n", path.c_str(),
                ps.static_bvh.triangles.size(), ps.patch_count(), n, threads);

    LineBatcher batcher(cl, ps, 1, 0, 1);
    const std::size_t batch = 65536;
    std::vector<std::vector<MfLine>> b_rays;
    std::vector<std::vector<std::uint32_t>> b_from;
    for (std::size_t first = 0; first < n; first += batch) {
        const std::size_t e = std::min(n, first + batch);
        b_rays.emplace_back(rays.begin() + std::ptrdiff_t(first), rays.begin() + std::ptrdiff_t(e));
        b_from.emplace_back(from.begin() + std::ptrdiff_t(first), from.begin() + std::ptrdiff_t(e));
    }
    BatchHits bh;
    StageTimes warm;
    batcher.run_given(b_rays[0], b_from[0], bh, warm);  // the kernel's build and first launch
    const auto tb = std::chrono::steady_clock::now();
    EmbreeScene es(ps.static_bvh.triangles, threads, false);
    const double build_s = seconds_since(tb);

    double ours_s = 1e30, stage_s = 1e30, embree_s = 1e30;
    std::uint64_t ours_kept = 0, embree_met = 0;
    for (int rep = 0; rep < repeats; ++rep) {
        StageTimes t;
        std::uint64_t kept = 0;
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t b = 0; b < b_rays.size(); ++b) {
            batcher.run_given(b_rays[b], b_from[b], bh, t);
            kept += bh.static_hits.size();
        }
        const double s = seconds_since(t0);
        if (s < ours_s) {
            ours_s = s;
            stage_s = t.intersect;
        }
        ours_kept = kept;

        std::atomic<std::uint64_t> met{0};
        const auto t1 = std::chrono::steady_clock::now();
        std::vector<std::thread> pool;
        for (int th = 0; th < threads; ++th)
            pool.emplace_back([&, th] {
                std::uint64_t m = 0;
                for (std::size_t i = n * std::size_t(th) / std::size_t(threads);
                     i < n * std::size_t(th + 1) / std::size_t(threads); ++i)
                    m += es.closest(rays[i], MF_SOURCE_T) >= 0.0f;
                met += m;
            });
        for (auto& p : pool) p.join();
        embree_s = std::min(embree_s, seconds_since(t1));
        embree_met = met;
    }
    std::printf("  ours   (%s): %7.3f s  %7.3f M rays/s  (intersect stage %.3f s; %llu hits kept up to "
                "the first place)\n",
                cl.device_name().c_str(), ours_s, double(n) / ours_s / 1e6, stage_s,
                static_cast<unsigned long long>(ours_kept));
    std::printf("  Embree (%s, closest hit, build %.2f s): %7.3f s  %7.3f M rays/s  (%llu rays meet a "
                "triangle)\n",
                RTC_VERSION_STRING, build_s, embree_s, double(n) / embree_s / 1e6,
                static_cast<unsigned long long>(embree_met));
    std::printf("  ours / Embree: %.2f of Embree's rays per second (%.2f in the intersect stage)\n",
                embree_s / ours_s, embree_s / stage_s);

    // the least work this hierarchy allows: over the first (up to) 20,000 rays
    const std::vector<MfWideNode> wide = widen_bvh(ps.static_bvh);
    const std::size_t sample = std::min<std::size_t>(n, 20000);
    std::uint64_t nodes = 0, tests = 0;
    for (std::size_t i = 0; i < sample; ++i) {
        const float t = es.closest(rays[i], MF_SOURCE_T);
        count_must_visit(wide, rays[i], t < 0.0f ? 1.0f : t, &nodes, &tests);
    }
    std::printf("  per ray, the least any traversal of our 8-wide hierarchy (%zu nodes) does: %.1f wide nodes "
                "entered, %.1f triangles tested\n",
                wide.size(), double(nodes) / double(sample), double(tests) / double(sample));
}

}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    std::vector<std::string> scenes;
    std::uint64_t rays = 1000000;
    int threads = 2, repeats = 3;
    float patch_size = 0.0f;
    std::string device;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--rays" && i + 1 < argc) rays = parse_count(argv[++i], "--rays");
        else if (a == "--threads" && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
        else if (a == "--patch-size" && i + 1 < argc) patch_size = static_cast<float>(std::atof(argv[++i]));
        else if (a == "--device" && i + 1 < argc) device = argv[++i];
        else scenes.push_back(a);
    }
    if (scenes.empty())
        scenes = {std::string(MFLM_SOURCE_DIR) + "/data/test1_room.gltf",
                  std::string(MFLM_SOURCE_DIR) + "/data/furnished_room_20k.glb",
                  std::string(MFLM_SOURCE_DIR) + "/data/furnished_room_200k.glb"};
    ::setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(threads).c_str(), 0);
    try {
        ClContext cl(device);
        for (const auto& s : scenes) bench(s, rays, threads, cl, repeats, patch_size);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_first_shot: %s\n", e.what());
        return 1;
    }
    return 0;
}
