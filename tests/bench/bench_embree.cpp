// bench_embree.cpp — our static intersection against Embree 3 on the same scene and the same
// global lines, every hit collected, on T threads: lines/s, hits/s and their ratio. Prints
// figures, asserts nothing. Built only when libembree-dev is installed.
//   bench_embree [SCENE...] [--lines N] [--threads T] [--device SPEC]
//                [--lines-from sphere|bundles|both] [--bundle-side M] [--batch LINES]
//                [--repeats R] [--quick] [--patch-size L]
// Both constructions by default: lines through the sphere, then parallel bundles of the side a
// default solve of the scene uses (cells about a default patch wide; --bundle-side overrides).
// --quick prints the figures of ours and Embree only (no host reference, no work counts);
// --patch-size L cuts the polygons into patches as a solve does (default: the file's polygons).
// Ours and Embree run one after the other R times (default 3); the best time of each counts.
// With bundles, N counts the lines that meet the scene's box (the grid cells outside it are
// empty lines our kernel never touches); Embree is given those lines only.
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
#include "accel/bvh.h"
#include "engine/line_batch.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "util/parse.h"
#include "embree_scene.h"

using namespace mflm;

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Nodes whose box the line meets and triangles it is tested against, counted over the same
// hierarchy the kernel traverses: the work of one line.
void count_work(const Bvh& bvh, unsigned ni, const float o[3], const float inv_d[3],
                std::uint64_t* nodes, std::uint64_t* tests) {
    const MfBvhNode& n = bvh.nodes[ni];
    if (!mf_line_meets_node(o, inv_d, n.bmin, n.bmax)) return;
    ++*nodes;
    if (n.count == 0) {
        count_work(bvh, n.child_or_first, o, inv_d, nodes, tests);
        count_work(bvh, n.child_or_first + 1, o, inv_d, nodes, tests);
    } else {
        *tests += n.count;
    }
}

// The same count over the 8-wide hierarchy: wide nodes the line enters (its box met) and child
// boxes it tests (eight a node entered).
void count_wide_work(const std::vector<MfWideNode>& wide, const float o[3], const float inv_d[3],
                     std::uint64_t* nodes) {
    std::vector<std::uint32_t> stack{0u};
    while (!stack.empty()) {
        const MfWideNode& n = wide[stack.back()];
        stack.pop_back();
        ++*nodes;
        for (int k = 0; k < MF_WIDTH; ++k) {
            if (n.child[k] == MF_NO_CHILD || n.count[k] != 0) continue;
            const float lo[3] = {n.lo_x[k], n.lo_y[k], n.lo_z[k]};
            const float hi[3] = {n.hi_x[k], n.hi_y[k], n.hi_z[k]};
            if (mf_line_meets_node(o, inv_d, lo, hi)) stack.push_back(n.child[k]);
        }
    }
}

// The work of bundle b over the 8-wide hierarchy, as intersect_bundles.cl's traversal does it
// for one bundle: nodes visited (`tests`: one bundle-node test each), triangle lanes met (the
// candidates rasterized), and the nodes visited marked in `seen` (a packet's node fetches are
// the union over its bundles).
void count_bundle_work(const std::vector<MfWideNode>& wide, const MfLineParams& prm, std::uint64_t b,
                       std::uint64_t* tests, std::uint64_t* candidates, std::vector<char>& seen) {
    const MfBundle bd = mf_bundle(&prm, b);
    const float inv_h = 1.0f / bd.h;
    float ux[3], vy[3], ox = prm.radius * inv_h - bd.jx, oy = prm.radius * inv_h - bd.jy;
    for (int a = 0; a < 3; ++a) {
        ux[a] = bd.u[a] * inv_h;
        vy[a] = bd.v[a] * inv_h;
        ox -= prm.centre[a] * bd.u[a] * inv_h;
        oy -= prm.centre[a] * bd.v[a] * inv_h;
    }
    const float m = 1e-4f;  // cells: about the kernel's margin
    const auto top = static_cast<float>(prm.bundle_side - 1);
    std::vector<std::uint32_t> stack{0u};
    while (!stack.empty()) {
        const MfWideNode& n = wide[stack.back()];
        seen[stack.back()] = 1;
        stack.pop_back();
        ++*tests;
        for (int k = 0; k < MF_WIDTH; ++k) {
            if (n.child[k] == MF_NO_CHILD) continue;
            const float c[3] = {0.5f * (n.lo_x[k] + n.hi_x[k]), 0.5f * (n.lo_y[k] + n.hi_y[k]),
                                0.5f * (n.lo_z[k] + n.hi_z[k])};
            const float e[3] = {0.5f * (n.hi_x[k] - n.lo_x[k]), 0.5f * (n.hi_y[k] - n.lo_y[k]),
                                0.5f * (n.hi_z[k] - n.lo_z[k])};
            float gx = ox, gy = oy, rx = m, ry = m;
            for (int a = 0; a < 3; ++a) {
                gx += c[a] * ux[a];
                gy += c[a] * vy[a];
                rx += e[a] * std::fabs(ux[a]);
                ry += e[a] * std::fabs(vy[a]);
            }
            const float x0 = std::max(std::ceil(gx - rx), 0.0f), x1 = std::min(std::floor(gx + rx), top);
            const float y0 = std::max(std::ceil(gy - ry), 0.0f), y1 = std::min(std::floor(gy + ry), top);
            if (!(x0 <= x1) || !(y0 <= y1)) continue;
            if (n.count[k] == 0) stack.push_back(n.child[k]);
            else *candidates += n.count[k];
        }
    }
}

void bench(const std::string& path, std::uint64_t n_lines, int threads, ClContext& cl,
           bool bundles, std::uint32_t bundle_side, std::uint32_t batch, int repeats, bool quick,
           float patch_size) {
    Scene scene = load_gltf_scene(path);
    // by default a patch size past the scene's extent: the patches are the file's polygons; both
    // tracers see the same triangles either way
    PatchScene ps = prepare_patch_scene(scene, default_frames(scene, 24.0f), patch_size > 0.0f ? patch_size : 1e6f);
    ps.frames.last = ps.frames.first;  // the static scene at frame 0
    // bundles of the side a default solve of this scene uses: cells about a default patch wide
    if (bundles && bundle_side == 0) bundle_side = bundle_side_for(ps.radius, default_patch_size(scene));
    if (!bundles) bundle_side = 0;
    const auto& tris = ps.static_bvh.triangles;
    // the line space: lines through the sphere 0 .. N-1, or bundle slots of which the ones
    // meeting the box are the lines
    const std::uint64_t seed = 1;
    const MfLineParams prm = line_params(ps, seed, bundle_side);
    std::uint64_t slots = n_lines;
    if (bundle_side > 0) {
        const std::uint64_t cells = std::uint64_t(bundle_side) * bundle_side;
        slots = static_cast<std::uint64_t>(std::ceil(double(n_lines) / bundle_line_share(ps)));
        slots = (slots + cells - 1) / cells * cells;
    }
    // batches as the solver makes them for one frame: 65536 lines, or whole bundles
    // (bundles_per_batch)
    if (batch == 0)
        batch = bundle_side > 0 ? bundles_per_batch(bundle_side) * bundle_side * bundle_side : 65536u;
    std::vector<MfLine> lines;
    for (std::uint64_t i = 0; i < slots; ++i) {
        const MfLine l = mf_line(&prm, i);
        if (bundle_side == 0 || mf_segment_meets_box(l.o, l.d, prm.box_min, prm.box_max))
            lines.push_back(l);
    }
    n_lines = lines.size();
    // the patches' own triangles, which the hierarchy held before it held polygons
    std::size_t patch_triangles = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        if (ps.group[p] < 0) patch_triangles += ps.polygon[p].n_corners == 4 ? 2 : 1;
    std::printf("\n%s: %zu triangles (the patches' own: %zu), %llu lines", path.c_str(), tris.size(),
                patch_triangles, static_cast<unsigned long long>(n_lines));
    if (bundle_side > 0)
        std::printf(" in %llu bundles of %u x %u (%.1f%% of the grid meets the box)",
                    static_cast<unsigned long long>(slots / (std::uint64_t(bundle_side) * bundle_side)),
                    bundle_side, bundle_side, 100.0 * double(n_lines) / double(slots));
    std::printf(", %d threads\n", threads);

    // ours: the intersection stage of a solve (lines made inside the kernel, all hits, sorted)
    LineBatcher batcher(cl, ps, seed, 0, 1, bundle_side);
    BatchHits bh;
    StageTimes warm;
    batcher.run(0, 4096, bh, warm);  // kernel build and first launch are not the cost of a line
    const double tb = now();
    EmbreeScene es(tris, threads);
    const double build_s = now() - tb;

    // ours (the intersection stage of a solve: lines made inside the kernel, all hits, sorted)
    // and Embree (the same lines, made on the host beforehand, every hit through the filter),
    // one after the other `repeats` times; the best time of each counts
    StageTimes times;
    std::uint64_t ours_hits = 0, embree_hits = 0;
    double ours_s = 1e30, embree_s = 1e30;
    for (int rep = 0; rep < repeats; ++rep) {
        StageTimes t_rep;
        std::uint64_t h = 0;
        const double t0 = now();
        for (std::uint64_t first = 0; first < slots; first += batch) {
            const auto n = static_cast<std::uint32_t>(std::min<std::uint64_t>(batch, slots - first));
            batcher.run(first, n, bh, t_rep);
            h += bh.static_hits.size();
        }
        const double s = now() - t0;
        if (s < ours_s) {
            ours_s = s;
            times = t_rep;
        }
        ours_hits = h;

        std::atomic<std::uint64_t> e_hits{0};
        const double t1 = now();
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t)
            pool.emplace_back([&, t] {
                HitCollector c;
                for (std::uint64_t i = n_lines * t / threads; i < n_lines * (t + 1) / threads; ++i)
                    es.intersect(lines[i], c);
                e_hits += c.hits;
            });
        for (auto& th : pool) th.join();
        embree_s = std::min(embree_s, now() - t1);
        embree_hits = e_hits;
    }
    std::printf("  ours: intersect stage %.3f s, merge (sorting the lists) %.3f s\n",
                times.intersect, times.merge);

    // the same traversal as the kernel, compiled by the host compiler (tells the kernel's code
    // generation apart from its algorithm)
    std::atomic<std::uint64_t> ref_hits{0};
    if (quick) {
        const double ours_lps = double(n_lines) / ours_s, embree_lps = double(n_lines) / embree_s;
        const double stage_lps = double(n_lines) / times.intersect;
        std::printf("  ours %.3f M lines/s (intersect stage %.3f), Embree %.3f: %.2f of Embree's "
                    "(intersect stage alone %.2f)\n",
                    ours_lps / 1e6, stage_lps / 1e6, embree_lps / 1e6, ours_lps / embree_lps,
                    stage_lps / embree_lps);
        return;
    }
    const double t2 = now();
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            std::vector<MfHit> h;
            std::uint64_t c = 0;
            for (std::uint64_t i = n_lines * t / threads; i < n_lines * (t + 1) / threads; ++i) {
                h.clear();
                reference_all_hits(ps.static_bvh, lines[i].o, lines[i].d, h);
                c += h.size();
            }
            ref_hits += c;
        });
    for (auto& th : pool) th.join();
    const double ref_s = now() - t2;

    std::uint64_t nodes = 0, tests = 0, wide_nodes = 0;
    const std::vector<MfWideNode> wide = widen_bvh(ps.static_bvh);
    const std::uint64_t sample = std::min<std::uint64_t>(n_lines, 20000);
    for (std::uint64_t i = 0; i < sample; ++i) {
        const float inv_d[3] = {1.0f / lines[i].d[0], 1.0f / lines[i].d[1], 1.0f / lines[i].d[2]};
        if (!ps.static_bvh.nodes.empty()) {
            count_work(ps.static_bvh, 0, lines[i].o, inv_d, &nodes, &tests);
            count_wide_work(wide, lines[i].o, inv_d, &wide_nodes);
        }
    }
    std::uint64_t lanes = 0;
    for (const MfWideNode& w : wide)
        for (int k = 0; k < MF_WIDTH; ++k) lanes += w.child[k] != MF_NO_CHILD;
    // bundles: the traversal's own work over the first (up to) 256 bundles, in packets of 64
    std::uint64_t b_tests = 0, b_candidates = 0, b_fetches = 0, b_lines = 0;
    if (bundle_side > 0 && !wide.empty()) {
        const std::uint64_t cells = std::uint64_t(bundle_side) * bundle_side;
        const std::uint64_t n_b = std::min<std::uint64_t>(256, slots / cells);
        std::vector<char> seen(wide.size(), 0);
        for (std::uint64_t b = 0; b < n_b; ++b) {
            if (b % 64 == 0) {
                for (char x : seen) b_fetches += std::uint64_t(x);
                std::fill(seen.begin(), seen.end(), 0);
            }
            count_bundle_work(wide, prm, b, &b_tests, &b_candidates, seen);
            for (std::uint64_t c = 0; c < cells; ++c) {
                const MfLine l = mf_line(&prm, b * cells + c);
                b_lines += mf_segment_meets_box(l.o, l.d, prm.box_min, prm.box_max) ? 1 : 0;
            }
        }
        for (char x : seen) b_fetches += std::uint64_t(x);
    }

    // the hits of the first slots' lines, compared (Embree's test is not ours: a few may differ)
    std::uint64_t differ = 0;
    const std::uint64_t check = std::min<std::uint64_t>(slots, 20000);
    batcher.run(0, static_cast<std::uint32_t>(check), bh, warm);
    for (std::uint64_t i = 0; i < check; ++i) {
        HitCollector c;
        std::vector<std::pair<float, std::uint32_t>> rec;
        c.record = &rec;
        es.intersect(mf_line(&prm, i), c);
        differ += rec.size() != bh.static_offsets[i + 1] - bh.static_offsets[i];
    }

    const double ours_lps = double(n_lines) / ours_s, embree_lps = double(n_lines) / embree_s;
    std::printf("  ours   (%s): %7.3f s  %7.3f M lines/s  %8.3f M hits/s  (%llu hits)\n",
                cl.device_name().c_str(), ours_s, ours_lps / 1e6, double(ours_hits) / ours_s / 1e6,
                static_cast<unsigned long long>(ours_hits));
    std::printf("  Embree (%s, build %.2f s): %7.3f s  %7.3f M lines/s  %8.3f M hits/s  (%llu hits)\n",
                RTC_VERSION_STRING, build_s, embree_s, embree_lps / 1e6,
                double(embree_hits) / embree_s / 1e6, static_cast<unsigned long long>(embree_hits));
    std::printf("  our C++ reference traversal (host compiler): %7.3f s  %7.3f M lines/s  (%llu hits)\n",
                ref_s, double(n_lines) / ref_s / 1e6, static_cast<unsigned long long>(ref_hits.load()));
    std::printf("  per line: %.1f nodes entered, %.1f triangles tested (hierarchy of %zu nodes); "
                "%.1f wide nodes entered (the kernels' 8-wide hierarchy: %zu nodes, %.1f of 8 "
                "lanes used, %.1f MB)\n",
                double(nodes) / double(sample), double(tests) / double(sample),
                ps.static_bvh.nodes.size(), double(wide_nodes) / double(sample), wide.size(),
                double(lanes) / double(std::max<std::size_t>(1, wide.size())),
                double(wide.size() * sizeof(MfWideNode)) / 1e6);
    if (b_lines > 0)
        std::printf("  bundles, per line: %.2f bundle-node tests, %.2f node fetches (packets of 64), "
                    "%.2f candidate triangles (the traversal's work, counted on the host)\n",
                    double(b_tests) / double(b_lines), double(b_fetches) / double(b_lines),
                    double(b_candidates) / double(b_lines));
    std::printf("  ours / Embree: %.2f of Embree's lines per second in the intersect stage, %.2f with "
                "the lists sorted too; hit counts differ on %llu of the first %llu lines\n",
                double(n_lines) / times.intersect / embree_lps, ours_lps / embree_lps,
                static_cast<unsigned long long>(differ), static_cast<unsigned long long>(check));
}

}  // namespace

int main(int argc, char** argv) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    std::vector<std::string> scenes;
    std::uint64_t lines = 1000000;
    int threads = 2;
    std::string device;
    std::uint32_t bundle_side = 0, batch = 0;
    int repeats = 3;
    std::vector<bool> constructions = {false, true};  // sphere lines, then bundles
    bool quick = false;
    float patch_size = 0.0f;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") {
            quick = true;
            continue;
        }
        if (a == "--patch-size" && i + 1 < argc) {
            patch_size = static_cast<float>(std::atof(argv[++i]));
            continue;
        }
        if (a == "--lines-from" && i + 1 < argc) {
            const std::string v = argv[++i];
            if (v != "sphere" && v != "bundles" && v != "both") {
                std::fprintf(stderr, "bench_embree: --lines-from sphere|bundles|both\n");
                return 2;
            }
            if (v == "sphere") constructions = {false};
            if (v == "bundles") constructions = {true};
            continue;
        }
        if (a == "--batch" && i + 1 < argc) {
            batch = static_cast<std::uint32_t>(std::max(1, std::atoi(argv[++i])));
            continue;
        }
        if (a == "--repeats" && i + 1 < argc) {
            repeats = std::max(1, std::atoi(argv[++i]));
            continue;
        }
        if (a == "--bundle-side" && i + 1 < argc) {
            bundle_side = static_cast<std::uint32_t>(std::atoi(argv[++i]));
            continue;
        }
        if (a == "--lines" && i + 1 < argc) lines = parse_count(argv[++i], "--lines");
        else if (a == "--threads" && i + 1 < argc) threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--device" && i + 1 < argc) device = argv[++i];
        else scenes.push_back(a);
    }
    if (scenes.empty())
        scenes = {std::string(MFLM_SOURCE_DIR) + "/data/furnished_room_20k.glb",
                  std::string(MFLM_SOURCE_DIR) + "/data/furnished_room_200k.glb"};
    // PoCL takes its thread count when the platform starts
    ::setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(threads).c_str(), 0);
    try {
        ClContext cl(device);
        for (const auto& s : scenes)
            for (bool bundles : constructions)
                bench(s, lines, threads, cl, bundles, bundle_side, batch, repeats, quick, patch_size);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_embree: %s\n", e.what());
        return 1;
    }
    return 0;
}
