// test_stress.cpp — numerical stability under stress (ctest label stress): reflectance near 1,
// extreme scales and offsets, cracks (shared edges, T-junctions, coincident faces), degenerate
// triangles, float accumulation over 1e8 crossings, thousands of frames and a million patches.
// Every test prints its figures.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/multipath_transfer.h"
#include "support/test_scenes.h"
#include "support/test_util.h"
#include "support/view_factors.h"
#include "util/memory.h"

namespace mflm::testing {
namespace {

struct Figures {
    double mean = 0.0;    // area-weighted mean of B (red) over every patch
    double worst = 0.0;   // largest |B - expected| / expected over the patches
    double highest = 0.0; // largest B
};

Figures furnace_figures(const PatchScene& ps, const Solution& sol, double expected, int frame = 0) {
    Figures f;
    double a = 0.0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        const double b = sol.radiosity_at(frame, p, 0);
        a += ps.area[p];
        f.mean += ps.area[p] * b;
        f.worst = std::max(f.worst, std::fabs(b - expected) / expected);
        f.highest = std::max(f.highest, b);
    }
    f.mean /= a;
    return f;
}

SolveOptions lines(std::uint64_t n) {
    SolveOptions o;
    o.lines = n;
    return o;
}

// --- reflectance up to 0.99 -------------------------------------------------------------------

TEST(Stress, ClosedRoomConvergesToTheFurnaceAnswerUpToReflectance099) {
    // the last column: the same solve without the chain-end flush (the bias the flush removes)
    std::printf("%6s %8s %12s %12s %10s %10s %10s %12s\n", "rho", "patches", "expected", "mean",
                "rel.err", "worst", "lost", "no flush");
    struct Case { float rho, patch; };
    for (Case c : {Case{0.5f, 0.5f}, Case{0.9f, 0.5f}, Case{0.99f, 0.5f}, Case{0.8f, 1.0f / 16.0f}}) {
        const float rho = c.rho, le = float(1.0 / kPi);  // E = 1
        PatchScene ps = prepared(furnace_room(1.0f, rho, le), "stress_furnace.gltf", c.patch);
        Solution sol = solve(test_cl(), ps, lines(1000000));
        SolveOptions unflushed = lines(1000000);
        unflushed.flush = 0.0;
        const double raw = furnace_figures(ps, solve(test_cl(), ps, unflushed), 1.0).mean;
        const double expected = 1.0 / (1.0 - double(rho));
        const Figures f = furnace_figures(ps, sol, expected);
        std::printf("%6.2f %8zu %12.4f %12.4f %9.3f%% %9.2f%% %10llu %11.3f%%\n", double(rho),
                    ps.patch_count(), expected, f.mean, 100.0 * (f.mean - expected) / expected,
                    100.0 * f.worst, static_cast<unsigned long long>(sol.counts.lost_sends),
                    100.0 * (raw - expected) / expected);
        // no power created: the mean stays under the bound but for the noise of the crossings
        EXPECT_LT(f.mean, expected * (1.0 + 0.01)) << "rho " << rho;
        // and nothing lost: the flush at the end of each chain leaves little unshot
        EXPECT_GT(f.mean, expected * (1.0 - 0.005)) << "rho " << rho;
        EXPECT_TRUE(std::isfinite(f.highest));
        EXPECT_EQ(sol.counts.lost_sends, 0u) << "a closed room leaked";
    }
}

// --- scale and position -----------------------------------------------------------------------

GScene transformed(GScene s, float scale, glm::vec3 offset) {
    for (auto& m : s.meshes)
        for (auto& p : m.positions) p = p * scale + offset;
    return s;
}

TEST(Stress, SameAnswerAtEveryScaleAndFarFromTheOrigin) {
    const double F = parallel_view_factor(1.0, 1.0, 1.0);
    const double le = 1.0, rho = 0.5;
    const double expected = rho * kPi * le * F;  // receiver B (the emitter reflects nothing)
    std::printf("%10s %10s %12s %12s %10s\n", "scale", "offset", "receiver B", "expected", "z");
    struct Case { float scale; float offset; };
    double at_unit = 0.0;
    for (Case c : {Case{1.0f, 0.0f}, Case{1e-3f, 0.0f}, Case{1e4f, 0.0f}, Case{1.0f, 1e5f},
                   Case{1e-3f, 1e5f * 1e-3f}}) {
        GScene s = transformed(parallel_squares(1.0f, float(rho), float(le)), c.scale,
                               glm::vec3(c.offset, -c.offset, c.offset));
        PatchScene ps = prepared(s, "stress_scaled.gltf", 0.25f * c.scale);
        Solution sol = solve(test_cl(), ps, lines(1000000));
        const double b = mesh_radiosity(ps, sol, "receiver", 0);
        double se2 = 0.0, area = 0.0;
        for (const auto& m : ps.meshes)
            if (m.name == "receiver")
                for (std::uint32_t p = m.first; p < m.first + m.count; ++p) {
                    const double se = sol.standard_error[p * 3];
                    se2 += double(ps.area[p]) * ps.area[p] * se * se;
                    area += ps.area[p];
                }
        const double sigma = std::sqrt(se2) / area;
        const double z = (b - expected) / sigma;
        std::printf("%10g %10g %12.6f %12.6f %10.2f\n", double(c.scale), double(c.offset), b,
                    expected, z);
        EXPECT_LT(std::fabs(z), 4.5) << "scale " << c.scale << " offset " << c.offset;
        if (c.scale == 1.0f && c.offset == 0.0f) at_unit = b;
        // the same lines relative to the scene: the scaled answers agree far inside the noise
        if (c.offset == 0.0f) {
            EXPECT_NEAR(b, at_unit, 0.1 * sigma) << "scale " << c.scale;
        }
    }
}

// Georeferenced models: a closed furnace (rho 0.6, E = 1: B = 2.5 exactly) and the parallel
// squares placed at survey coordinates (4.2e5, 30, 4.6e6) by their node, and the furnace with its
// positions themselves 1e5 m out, give the answers they give at the origin: the engine composes
// transforms in double and takes the scene's centre off before anything becomes float.
TEST(Stress, GeoreferencedScenesGiveTheAnswersOfTheOrigin) {
    const glm::vec3 survey(4.2e5f, 30.0f, 4.6e6f);
    const float rho = 0.6f, le = float(1.0 / kPi);
    std::printf("%-34s %12s %12s %10s\n", "furnace", "mean B", "expected", "z");
    double at_origin = 0.0;
    for (int c = 0; c < 3; ++c) {
        GScene s = furnace_room(3.0f, rho, le);
        if (c == 1) s.meshes[0].translation = survey;
        if (c == 2) s = transformed(s, 1.0f, glm::vec3(1e5f, -1e5f, 1e5f));
        PatchScene ps = prepared(s, "stress_geo_furnace.gltf", 0.5f);
        const Solution sol = solve(test_cl(), ps, lines(1000000));
        const Figures f = furnace_figures(ps, sol, 2.5);
        double se2 = 0.0, area = 0.0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p) {
            se2 += double(ps.area[p]) * ps.area[p] * double(sol.standard_error[p * 3]) * sol.standard_error[p * 3];
            area += ps.area[p];
        }
        const double sigma = std::sqrt(se2) / area;
        const char* where[] = {"at the origin", "node at (4.2e5, 30, 4.6e6)", "positions 1e5 out"};
        std::printf("%-34s %12.5f %12.5f %10.2f\n", where[c], f.mean, 2.5, (f.mean - 2.5) / sigma);
        EXPECT_LT(std::fabs(f.mean - 2.5), 4.0 * sigma + 0.003) << where[c];  // 0.003: the chain ends
        EXPECT_EQ(sol.counts.lost_sends, 0u) << where[c] << ": the room leaked";
        if (c == 0) at_origin = f.mean;
        else EXPECT_NEAR(f.mean, at_origin, 2.0 * sigma) << where[c];
    }
    const double F = parallel_view_factor(1.0, 1.0, 1.0);
    const double expected = 0.5 * kPi * F;
    double b0 = 0.0;
    for (int c = 0; c < 2; ++c) {
        GScene s = parallel_squares(1.0f, 0.5f, 1.0f);
        if (c == 1)
            for (auto& m : s.meshes) m.translation = survey;
        PatchScene ps = prepared(s, "stress_geo_squares.gltf", 0.25f);
        const Solution sol = solve(test_cl(), ps, lines(1000000));
        const double b = mesh_radiosity(ps, sol, "receiver", 0);
        std::printf("%-34s %12.5f %12.5f\n", c ? "squares at survey coordinates" : "squares at the origin", b, expected);
        if (c == 0) b0 = b;
        else EXPECT_NEAR(b, b0, 2e-3 * b0);  // the same lines relative to the scene
        EXPECT_NEAR(b / expected, 1.0, 0.02);
    }
}

// --- cracks: shared edges, T-junctions, coincident and overlapping faces, degenerate triangles --

// A closed unit furnace whose floor is split into 2x2 quads: the split points are T-junctions on
// the walls' edges, which share no vertex with them.
GScene t_junction_furnace(float rho, float le) {
    GScene s = furnace_room(1.0f, rho, le);
    GMesh& room = s.meshes[0];
    GMesh walls;
    walls.name = "room";
    // keep the five faces not at y = 0 (box faces are quads of 4 positions each)
    for (std::size_t q = 0; q + 3 < room.positions.size(); q += 4) {
        bool floor = true;
        for (std::size_t k = 0; k < 4; ++k) floor = floor && room.positions[q + k].y == 0.0f;
        if (floor) continue;
        walls.quad(room.positions[q], room.positions[q + 1], room.positions[q + 2],
                   room.positions[q + 3]);
    }
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
            const float x0 = 0.5f * i, z0 = 0.5f * j, x1 = x0 + 0.5f, z1 = z0 + 0.5f;
            walls.quad_facing({x0, 0, z0}, {x1, 0, z0}, {x1, 0, z1}, {x0, 0, z1}, {0.5f, 1, 0.5f});
        }
    room = walls;
    return s;
}

TEST(Stress, NoLeakThroughSharedEdgesTJunctionsOrCoincidentFaces) {
    const float rho = 0.8f, le = float(1.0 / kPi);
    const double expected = 1.0 / (1.0 - rho);
    std::printf("%-26s %8s %10s %9s %12s %12s\n", "scene", "patches", "mean B", "rel.err",
                "lost sends", "sends");
    auto run = [&](const char* name, GScene s, float patch) {
        std::vector<std::string> warnings;
        Scene scene = load_gltf_scene(write_temp(s, "stress_crack.gltf"));
        PatchScene ps = prepare_patch_scene(scene, default_frames(scene, 24.0f), patch, &warnings);
        Solution sol = solve(test_cl(), ps, lines(1000000));
        const Figures f = furnace_figures(ps, sol, expected);
        std::printf("%-26s %8zu %10.4f %8.3f%% %12llu %12llu\n", name, ps.patch_count(), f.mean,
                    100.0 * (f.mean - expected) / expected,
                    static_cast<unsigned long long>(sol.counts.lost_sends),
                    static_cast<unsigned long long>(sol.counts.sends));
        EXPECT_NEAR(f.mean, expected, 0.01 * expected) << name;
        // a send into the void is light leaving a closed room: a crack (a line grazing a corner
        // closer than the coincidence tolerance may lose one)
        EXPECT_LE(double(sol.counts.lost_sends), 1e-5 * double(sol.counts.sends)) << name;
        return warnings;
    };
    // fine grids: lines through millions of shared edges and vertices
    run("grid of shared edges", furnace_room(1.0f, rho, le), 1.0f / 16.0f);
    run("T-junctions", t_junction_furnace(rho, le), 0.25f);
    // copies: a second material (no emission, same reflectance) so that the copies add no light;
    // they must take the room's light as mirrors, B = rho E / (1 - rho), and leak nothing
    auto mean_of = [&](const PatchScene& ps, const Solution& sol, const std::string& mesh) {
        return mesh_radiosity(ps, sol, mesh, 0);
    };
    auto run_copies = [&](const char* name, GScene s) {
        Scene scene = load_gltf_scene(write_temp(s, "stress_copies.gltf"));
        PatchScene ps = prepare_patch_scene(scene, default_frames(scene, 24.0f), 0.25f);
        Solution sol = solve(test_cl(), ps, lines(1000000));
        const double room = mean_of(ps, sol, "room"), copy = mean_of(ps, sol, "copy");
        std::printf("%-26s %8zu %10.4f %8.3f%% %12llu %12llu   copy %.4f (expected %.4f)\n", name,
                    ps.patch_count(), room, 100.0 * (room - expected) / expected,
                    static_cast<unsigned long long>(sol.counts.lost_sends),
                    static_cast<unsigned long long>(sol.counts.sends), copy, rho * expected);
        EXPECT_NEAR(room, expected, 0.01 * expected) << name;
        EXPECT_NEAR(copy, rho * expected, 0.02 * expected) << name;
        EXPECT_LE(double(sol.counts.lost_sends), 1e-5 * double(sol.counts.sends)) << name;
    };
    {  // the whole room given twice, on the same planes
        GScene twice = furnace_room(1.0f, rho, le);
        twice.materials.push_back({"copy", glm::vec3(rho), glm::vec3(0.0f), 1.0f, false});
        GMesh again = twice.meshes[0];
        again.name = "copy";
        again.material = 1;
        twice.meshes.push_back(again);
        run_copies("coincident faces", twice);
    }
    {  // an extra quad lying on part of the floor
        GScene overlap = furnace_room(1.0f, rho, le);
        overlap.materials.push_back({"copy", glm::vec3(rho), glm::vec3(0.0f), 1.0f, false});
        GMesh patch;
        patch.name = "copy";
        patch.material = 1;
        patch.quad_facing({0.2f, 0, 0.2f}, {0.7f, 0, 0.2f}, {0.7f, 0, 0.6f}, {0.2f, 0, 0.6f},
                          {0.5f, 1, 0.5f});
        overlap.meshes.push_back(patch);
        run_copies("overlapping faces", overlap);
    }
    // zero-area and needle triangles inside the room: dropped, with a warning
    GScene degenerate = furnace_room(1.0f, rho, le);
    {
        GMesh junk;
        junk.name = "junk";
        junk.triangle({0.3f, 0.3f, 0.3f}, {0.6f, 0.3f, 0.3f}, {0.9f, 0.3f, 0.3f});     // collinear
        junk.triangle({0.3f, 0.5f, 0.3f}, {0.3f, 0.5f, 0.3f}, {0.3f, 0.6f, 0.3f});     // repeated
        junk.triangle({0.1f, 0.4f, 0.5f}, {0.9f, 0.4f, 0.5f}, {0.5f, 0.40001f, 0.5f});  // needle
        degenerate.meshes.push_back(junk);
    }
    auto w = run("zero-area and needles", degenerate, 0.25f);
    bool warned = false;
    for (const auto& s : w) warned = warned || s.find("dropped 3 zero-area") != std::string::npos;
    EXPECT_TRUE(warned) << "the dropped triangles were not reported";
}

// --- float accumulation over 1e8 crossings --------------------------------------------------------

TEST(Stress, AccumulationOverAHundredMillionCrossingsStaysExact) {
    // two patches sending to each other, one line after another, 1e8 crossings: the accumulated
    // power against the same recursion in double, with the counters banked every kBankAdditions
    // lines (the solver's period when a patch is crossed by every line) and, for comparison,
    // never banked.
    const std::uint64_t n = 100000000;
    const float e = 1e-3f, rho = 0.5f;
    auto run = [&](bool bank, double* reference) {
        MultipathCounters c(2, 1, {e, e, e, e, e, e}, {rho, rho, rho, rho, rho, rho});
        std::vector<float> scratch;
        const Send sends[2] = {{0, 1}, {1, 0}};
        double u0 = 0, u1 = 0, acc = 0;  // the double recursion (one channel, patch 0)
        for (std::uint64_t i = 0; i < n; ++i) {
            c.apply(sends, 2, 0, 1, scratch);
            // both send exit + unshot, then receive the other's
            const double t0 = double(e) + u0, t1 = double(e) + u1;
            u0 = double(rho) * t1;
            u1 = double(rho) * t0;
            acc += double(rho) * t1;
            if (bank && (i + 1) % MultipathCounters::kBankAdditions == 0) c.bank_accumulated();
        }
        *reference = acc;
        return double(c.accumulated(0, 0, 0));
    };
    double ref_banked = 0, ref_plain = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const double banked = run(true, &ref_banked);
    const double plain = run(false, &ref_plain);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double drift_banked = std::fabs(banked - ref_banked) / ref_banked;
    const double drift_plain = std::fabs(plain - ref_plain) / ref_plain;
    std::printf("1e8 crossings (%.1fs): float sums banked into double every %u lines drift %.2e, "
                "one float sum drifts %.2e (double reference %.6g)\n",
                secs, MultipathCounters::kBankAdditions, drift_banked, drift_plain, ref_banked);
    // a patch crossed by every line is the worst case; 1e8 lines leave a noise of about 1e-4
    EXPECT_LT(drift_banked, 3e-5);
    EXPECT_LT(drift_banked, drift_plain);
}

TEST(Stress, TenMillionLinesInOneChainMatchTheAnalyticAnswer) {
    const float rho = 0.7f;
    PatchScene ps = prepared(furnace_room(1.0f, rho, float(1.0 / kPi)), "stress_long.gltf", 0.5f);
    SolveOptions o = lines(10000000);
    o.error_batches = 1;  // one long chain: every counter takes millions of additions
    const auto t0 = std::chrono::steady_clock::now();
    Solution sol = solve(test_cl(), ps, o);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double expected = 1.0 / (1.0 - rho);
    const Figures f = furnace_figures(ps, sol, expected);
    std::printf("1e7 lines, one chain, %zu patches (%.1fs): mean B %.5f (expected %.5f, %.3f%%), "
                "worst patch %.3f%%\n",
                ps.patch_count(), secs, f.mean, expected, 100.0 * (f.mean - expected) / expected,
                100.0 * f.worst);
    // the noise at 1e7 lines is about 0.1% per patch: a float sum that stalled would lose far more
    EXPECT_NEAR(f.mean, expected, 0.002 * expected);
    EXPECT_LT(f.worst, 0.01);
}

// --- thousands of frames ------------------------------------------------------------------------

TEST(Stress, TwoThousandFramesInOnePassEqualTheirIndependentSolves) {
    const int frames = 2000;
    GScene s = sliding_plate(frames);
    Scene scene = load_gltf_scene(write_temp(s, "stress_frames.gltf"));
    FrameRange all = default_frames(scene, 24.0f);
    ASSERT_EQ(all.count(), frames);
    PatchScene ps = prepare_patch_scene(scene, all, 0.25f);
    SolveOptions o = lines(50000);
    const std::uint64_t before = peak_rss_bytes();
    const auto t0 = std::chrono::steady_clock::now();
    Solution sol = solve(test_cl(), ps, o);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(double(peak_rss_bytes() - before), 400e6) << "memory grew with the frames";
    std::printf("%d frames, %zu patches, 5e4 lines in one pass: %.1fs, counters %.1f MB, peak "
                "memory %.0f MB\n",
                frames, ps.patch_count(), secs, double(sol.counter_bytes) / 1e6,
                double(peak_rss_bytes()) / 1e6);
    for (int f : {0, 1234, frames - 1}) {  // (same lines: the very same numbers)
        FrameRange one = all;
        one.first = one.last = f;
        PatchScene p1 = prepare_patch_scene(scene, one, 0.25f);
        Solution s1 = solve(test_cl(), p1, o);
        double worst = 0.0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p)
            worst = std::max(worst, double(std::fabs(s1.radiosity_at(0, p, 0) -
                                                      sol.radiosity_at(f, p, 0))));
        std::printf("  frame %4d: largest difference from its independent solve %.2g\n", f, worst);
        EXPECT_LE(worst, 1e-5) << "frame " << f;
    }
}

// --- a million patches --------------------------------------------------------------------------

TEST(Stress, AMillionPatchesInBoundedReportedMemory) {
    const std::uint64_t before = peak_rss_bytes();
    PatchScene ps = prepared(furnace_room(1.0f, 0.5f, float(1.0 / kPi)), "stress_million.gltf",
                             1.0f / 409.0f);
    ASSERT_GE(ps.patch_count(), 1000000u);
    SolveOptions o = lines(200000);
    const auto t0 = std::chrono::steady_clock::now();
    Solution sol = solve(test_cl(), ps, o);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::uint64_t peak = peak_rss_bytes();
    const Figures f = furnace_figures(ps, sol, 2.0);
    std::printf("%zu patches, 2e5 lines: solve %.1fs, counters %.1f MB, peak memory %.0f MB "
                "(%.0f MB before), mean B %.4f (expected 2)\n",
                ps.patch_count(), secs, double(sol.counter_bytes) / 1e6, double(peak) / 1e6,
                double(before) / 1e6, f.mean);
    // bounded: about a kilobyte a patch (geometry, BVH, counters, answers) over what was there
    EXPECT_LT(double(peak - std::min(peak, before)), 1500.0 * double(ps.patch_count()));
    // 0.2 lines a patch: most power received is never sent on, so the mean is low; it is the
    // memory this test is about
    EXPECT_GT(f.mean, 1.6);
    EXPECT_LT(f.mean, 2.02);
}

}  // namespace
}  // namespace mflm::testing
