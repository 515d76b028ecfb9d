// test_analytic.cpp — the estimator against answers known in closed form, with tolerances derived
// from the line count (4 standard errors: a false failure about once in 16000 runs).
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_util.h"
#include "support/view_factors.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// Relative standard error of a receiver fed by one emitter: the lines that cross the emitter
// toward the receiver are a Poisson count with mean N * 2 A_e F / S(box).
double relative_sigma(const PatchScene& ps, std::uint64_t lines, double area_e, double F) {
    return 1.0 / std::sqrt(double(lines) * 2.0 * area_e * F / ps.box_area());
}

// With the first shot the direct light of a receiver comes from the M rays of the emitter: a
// binomial count with success probability F.
double first_shot_sigma(const Solution& sol, double F) {
    return std::sqrt((1.0 - F) / (double(sol.counts.first_shot_rays) * F));
}

Solution run(const PatchScene& ps, std::uint64_t lines, double first_shot = SolveOptions{}.first_shot,
             std::uint64_t seed = 1, std::uint32_t bundle_side = 0) {
    SolveOptions o;
    o.lines = lines;
    if (bundle_side > 0) {
        o.lines_from = LineSource::Bundles;
        o.bundle_side = bundle_side;
    }
    o.seed = seed;
    o.first_shot = first_shot;
    return solve(test_cl(), ps, o);
}

}  // namespace

TEST(Analytic, ViewFactorFormulas) {
    EXPECT_NEAR(parallel_view_factor(1, 1, 1), 0.19982, 1e-4);
    EXPECT_NEAR(perpendicular_view_factor(1, 1, 1), 0.20004, 1e-4);
}

TEST(Analytic, ParallelSquares) {
    const float rho = 0.5f, le = 1.0f;
    PatchScene ps = prepared(parallel_squares(1.0f, rho, le), "a_par.gltf", 0.25f);
    const std::uint64_t N = 1000000;
    const double F = parallel_view_factor(1, 1, 1);
    const double exact = rho * kPi * le * F;  // B_r = rho E F (the emitter reflects nothing)
    for (double shot : {0.0, SolveOptions{}.first_shot}) {
        Solution sol = run(ps, N, shot);
        const double got = mesh_radiosity(ps, sol, "receiver", 0);
        const double sigma = shot > 0 ? first_shot_sigma(sol, F) : relative_sigma(ps, N, 1.0, F);
        std::printf("parallel squares (first shot %.2f): B = %.5f, exact %.5f, error %.2f%% "
                    "(sigma %.2f%%)\n",
                    shot, got, exact, 100 * (got / exact - 1), 100 * sigma);
        EXPECT_NEAR(got / exact, 1.0, 4 * sigma);
        EXPECT_NEAR(got / exact, 1.0, 0.02);  // the bar at one million lines
        EXPECT_NEAR(mesh_radiosity(ps, sol, "emitter", 0), kPi * le, 1e-5);
    }
}

// Parallel bundles carry the same density (the solver counts their lines by the box's share of
// the grid): without the first shot the global lines carry the direct light too, and the mean of
// sixteen seeds meets the answer within four of its standard errors; with the first shot (the
// default) one solve meets the 2% bar for small and large bundles. Consecutive bundles'
// directions spread evenly (the R2 sequence): one solve is no noisier than lines through the
// sphere (independent random directions were 5x noisier: 6.5% against 1.2%).
TEST(Analytic, ParallelSquaresWithBundles) {
    const float rho = 0.5f, le = 1.0f;
    PatchScene ps = prepared(parallel_squares(1.0f, rho, le), "a_par_b.gltf", 0.25f);
    const double F = parallel_view_factor(1, 1, 1);
    const double exact = rho * kPi * le * F;
    {
        const std::uint64_t N = 100000;
        std::vector<double> r;
        for (std::uint64_t seed = 1; seed <= 16; ++seed) {
            Solution sol = run(ps, N, 0.0, seed, 16);
            EXPECT_EQ(sol.counts.lines, N) << "the expected count of lines meeting the box";
            r.push_back(mesh_radiosity(ps, sol, "receiver", 0) / exact);
        }
        double mean = 0.0, var = 0.0;
        for (double x : r) mean += x / double(r.size());
        for (double x : r) var += (x - mean) * (x - mean) / double(r.size() - 1);
        const double se = std::sqrt(var / double(r.size()));
        std::printf("parallel squares, bundles of 16 x 16, no first shot, 16 seeds of %llu lines: "
                    "mean error %.2f%%, its standard error %.2f%% (one solve: %.2f%%; lines "
                    "through the sphere: %.2f%%)\n",
                    static_cast<unsigned long long>(N), 100 * (mean - 1), 100 * se,
                    100 * std::sqrt(var), 100 * relative_sigma(ps, N, 1.0, F));
        EXPECT_NEAR(mean, 1.0, 4 * se + 1e-3);
        EXPECT_LT(se, 0.03) << "too noisy to tell a bias";
        // 15 degrees of freedom: the spread is known to about 20%
        EXPECT_LT(std::sqrt(var), 1.5 * relative_sigma(ps, N, 1.0, F)) << "bundles' directions clump";
    }
    for (std::uint32_t side : {32u, 256u}) {
        Solution sol = run(ps, 1000000, SolveOptions{}.first_shot, 1, side);
        const double got = mesh_radiosity(ps, sol, "receiver", 0);
        std::printf("parallel squares, bundles of %u x %u, first shot: B = %.5f, exact %.5f, "
                    "error %.2f%%\n", side, side, got, exact, 100 * (got / exact - 1));
        EXPECT_NEAR(got / exact, 1.0, 0.02);
        EXPECT_NEAR(mesh_radiosity(ps, sol, "emitter", 0), kPi * le, 1e-5);
    }
}

// Bundles of the default side (cells about a patch wide, bundle_side_for) are as accurate per
// line as lines through the sphere, patch by patch: without the first shot, sixteen seeds of
// each, the receiver's patches spread no more with bundles (their mean variance, within the
// noise of estimating it). A bundle's lines share one direction, so neighbouring patches' errors
// go together: the whole mesh's mean is as little noisy only because consecutive bundles cover
// the directions evenly (with independent random directions it spread 2.2x the sphere's).
TEST(Analytic, BundlesOfTheDefaultSideAreAsAccuratePerPatch) {
    const float rho = 0.5f, le = 1.0f;
    PatchScene ps = prepared(parallel_squares(1.0f, rho, le), "a_par_auto.gltf", 0.25f);
    const MeshPatches* rec = nullptr;
    for (const auto& m : ps.meshes)
        if (m.name == "receiver") rec = &m;
    ASSERT_NE(rec, nullptr);
    const std::uint64_t N = 100000;
    const int seeds = 16;
    double patch_var[2] = {0, 0}, mesh_sd[2] = {0, 0};
    for (int b = 0; b < 2; ++b) {
        std::vector<std::vector<double>> per_patch(rec->count);
        std::vector<double> mesh;
        for (int seed = 1; seed <= seeds; ++seed) {
            SolveOptions o;
            o.lines = N;
            o.lines_from = b ? LineSource::Bundles : LineSource::Sphere;  // bundle_side 0: default
            o.seed = std::uint64_t(seed);
            o.first_shot = 0.0;
            const Solution sol = solve(test_cl(), ps, o);
            for (std::uint32_t k = 0; k < rec->count; ++k)
                per_patch[k].push_back(sol.radiosity_at(0, rec->first + k, 0));
            mesh.push_back(mesh_radiosity(ps, sol, "receiver", 0));
        }
        auto variance = [](const std::vector<double>& x) {
            double m = 0, v = 0;
            for (double y : x) m += y / double(x.size());
            for (double y : x) v += (y - m) * (y - m) / double(x.size() - 1);
            return std::pair<double, double>(m, v);
        };
        for (const auto& x : per_patch) {
            const auto [m, v] = variance(x);
            patch_var[b] += v / (m * m) / double(per_patch.size());
        }
        const auto [m, v] = variance(mesh);
        mesh_sd[b] = std::sqrt(v) / m;
    }
    std::printf("parallel squares, %d seeds of %llu lines, no first shot: a receiver patch's "
                "relative spread %.2f%% (sphere) and %.2f%% (bundles of %u x %u); the receiver's "
                "mean %.2f%% and %.2f%%\n",
                seeds, static_cast<unsigned long long>(N), 100 * std::sqrt(patch_var[0]),
                100 * std::sqrt(patch_var[1]), bundle_side_for(ps.radius, ps.patch_size),
                bundle_side_for(ps.radius, ps.patch_size), 100 * mesh_sd[0], 100 * mesh_sd[1]);
    // 16 patches x 15 degrees of freedom each: the variance ratio is known to about 10-15%
    EXPECT_LT(patch_var[1], 1.3 * patch_var[0]) << "bundles noisier per patch than sphere lines";
    // 15 degrees of freedom each: the ratio of spreads is known to about 25%
    EXPECT_LT(mesh_sd[1], 1.2 * mesh_sd[0]) << "a mesh's mean noisier with bundles";
}

TEST(Analytic, PerpendicularSquares) {
    const float rho = 0.5f, le = 1.0f;
    PatchScene ps = prepared(perpendicular_squares(rho, le), "a_perp.gltf", 0.25f);
    const std::uint64_t N = 1000000;
    Solution sol = run(ps, N);
    const double F = perpendicular_view_factor(1, 1, 1);
    const double exact = rho * kPi * le * F;
    const double got = mesh_radiosity(ps, sol, "receiver", 0);
    const double sigma = first_shot_sigma(sol, F);
    std::printf("perpendicular squares: B = %.5f, exact %.5f, error %.2f%% (sigma %.2f%%)\n", got,
                exact, 100 * (got / exact - 1), 100 * sigma);
    EXPECT_NEAR(got / exact, 1.0, 4 * sigma);
    EXPECT_NEAR(got / exact, 1.0, 0.02);
}

TEST(Analytic, FurnaceRoom) {
    const float rho = 0.6f, le = 1.0f;
    PatchScene ps = prepared(furnace_room(1.0f, rho, le), "a_furnace.gltf", 1.0f / 6.0f);
    ASSERT_EQ(ps.patch_count(), 216u);
    const std::uint64_t N = 1000000;
    Solution sol = run(ps, N);
    const double exact = kPi * le / (1.0 - rho);
    double sum2 = 0, worst = 0, mean = 0, area = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        double e = sol.radiosity_at(0, p, 0) / exact - 1.0;
        sum2 += e * e;
        worst = std::max(worst, std::fabs(e));
        mean += ps.area[p] * sol.radiosity_at(0, p, 0);
        area += ps.area[p];
    }
    double rms = std::sqrt(sum2 / double(ps.patch_count()));
    mean /= area;
    std::printf("furnace: mean B = %.4f (exact %.4f), patch RMS error %.2f%%, worst %.2f%%\n",
                mean, exact, 100 * rms, 100 * worst);
    EXPECT_LT(rms, 0.025);
    // the mean over 216 patches: the patch errors average down by sqrt(216)
    EXPECT_NEAR(mean / exact, 1.0, 4 * rms / std::sqrt(216.0) + 0.002);
}

// Energy balance: in a closed room everything emitted is absorbed (1 - rho) or still unshot.
TEST(Analytic, EnergyBalanceInAClosedRoom) {
    const float rho = 0.5f, le = 1.0f;
    PatchScene ps = prepared(furnace_room(2.0f, rho, le), "a_energy.gltf", 0.5f);
    Solution sol = run(ps, 400000);
    double emitted = 0, absorbed = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        emitted += ps.area[p] * ps.emission[p][0];
        // B = E + reflected; absorbed = (1 - rho)/rho * reflected power
        double reflected = ps.area[p] * (sol.radiosity_at(0, p, 0) - ps.emission[p][0]);
        absorbed += reflected * (1 - rho) / rho;
    }
    // the received power absorbed over a converged solution equals the emitted power
    std::printf("energy balance: absorbed / emitted = %.4f\n", absorbed / emitted);
    EXPECT_NEAR(absorbed / emitted, 1.0, 0.01);
}

TEST(Analytic, SlidingPlateOccludesThenFrees) {
    const int frames = 12;
    PatchScene ps = prepared(sliding_plate(frames), "a_slide.gltf", 0.25f);
    ASSERT_EQ(ps.frames.count(), frames);
    ASSERT_EQ(ps.groups.size(), 1u);
    const std::uint64_t N = 1000000;
    Solution sol = run(ps, N);
    const double F = parallel_view_factor(1, 1, 1);
    const double exact_free = 0.5 * kPi * 1.0 * F;
    double first = mesh_radiosity(ps, sol, "receiver", 0);
    double last = mesh_radiosity(ps, sol, "receiver", frames - 1);
    const double sigma = first_shot_sigma(sol, F);
    std::printf("sliding plate: receiver B frame 0 = %.5f (exact 0), last = %.5f (exact %.5f)\n",
                first, last, exact_free);
    EXPECT_EQ(first, 0.0);  // fully shadowed: no line reaches it (the plate is black)
    EXPECT_NEAR(last / exact_free, 1.0, 4 * sigma);
    // in between the receiver brightens monotonically (within noise)
    double prev = first;
    for (int f = 1; f < frames; ++f) {
        double b = mesh_radiosity(ps, sol, "receiver", f);
        EXPECT_GT(b, prev - 4 * sigma * exact_free) << "frame " << f;
        prev = b;
    }
}

// A moving emitter: light rises from 1 to 2 above the receiver; each frame matches its own view
// factor (moving emitters travel on the global lines, not the first shot).
TEST(Analytic, MovingEmitter) {
    GScene g = parallel_squares(1.0f, 0.5f, 1.0f);
    const int frames = 5;
    g.meshes[0].key_times = {0.0f, float(frames - 1) / 24.0f};
    g.meshes[0].key_translations = {glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 1.0f)};
    PatchScene ps = prepared(g, "a_moving_light.gltf", 0.5f);
    ASSERT_EQ(ps.groups.size(), 1u);
    const std::uint64_t N = 1000000;
    Solution sol = run(ps, N);
    EXPECT_EQ(sol.counts.first_shot_rays, 0u);
    for (int f = 0; f < frames; ++f) {
        const double c = 1.0 + double(f) / double(frames - 1);
        const double F = parallel_view_factor(1, 1, c);
        const double exact = 0.5 * kPi * F;
        const double got = mesh_radiosity(ps, sol, "receiver", f);
        const double sigma = relative_sigma(ps, N, 1.0, F);
        std::printf("moving emitter frame %d (distance %.2f): B = %.5f, exact %.5f (sigma %.2f%%)\n",
                    f, c, got, exact, 100 * sigma);
        EXPECT_NEAR(got / exact, 1.0, 4 * sigma) << "frame " << f;
    }
}

// The standard error from independent chains agrees with the one derived from the ray count
// (8 chains: the estimate itself scatters by about 1 / sqrt(2 * 7) = 27%, so a factor of two).
TEST(Analytic, StandardErrorFromChainsIsCalibrated) {
    PatchScene ps = prepared(parallel_squares(1.0f, 0.5f, 1.0f), "a_stderr.gltf", 0.25f);
    Solution sol = run(ps, 1000000);
    ASSERT_EQ(sol.error_batches, 8);
    ASSERT_EQ(sol.standard_error.size(), sol.radiosity.size());
    const double F = parallel_view_factor(1, 1, 1);
    const double exact = 0.5 * kPi * F;
    double area = 0, var = 0;
    for (const auto& m : ps.meshes)
        if (m.name == "receiver")
            for (std::uint32_t p = m.first; p < m.first + m.count; ++p) {
                const double a = ps.area[p], e = sol.standard_error[3 * p];
                area += a;
                var += a * a * e * e;
            }
    const double reported = std::sqrt(var) / area / exact;  // relative, mesh mean
    const double derived = first_shot_sigma(sol, F);
    std::printf("standard error of the receiver: reported %.3f%%, derived %.3f%%\n", 100 * reported,
                100 * derived);
    EXPECT_GT(reported, 0.4 * derived);
    EXPECT_LT(reported, 1.8 * derived);
}

// The global-transfer (Jacobi) variant reaches the same analytic answers.
TEST(Analytic, JacobiTransferMatchesTheAnswers) {
    {
        PatchScene ps = prepared(furnace_room(1.0f, 0.6f, 1.0f), "a_jacobi_furnace.gltf", 1.0f / 6.0f);
        SolveOptions o;
        o.lines = 300000;
        o.transfer = TransferRule::Jacobi;
        Solution sol = solve(test_cl(), ps, o);
        const double exact = kPi / (1.0 - 0.6);
        double mean = 0, area = 0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p) {
            mean += ps.area[p] * sol.radiosity_at(0, p, 0);
            area += ps.area[p];
        }
        mean /= area;
        std::printf("jacobi furnace: mean B = %.4f (exact %.4f), %llu iterations\n", mean, exact,
                    static_cast<unsigned long long>(sol.counts.iterations));
        EXPECT_NEAR(mean / exact, 1.0, 0.01);
        EXPECT_GT(sol.counts.iterations, 5u);
    }
    {
        PatchScene ps = prepared(sliding_plate(6), "a_jacobi_slide.gltf", 0.25f);
        SolveOptions o;
        o.lines = 1000000;
        o.transfer = TransferRule::Jacobi;
        Solution sol = solve(test_cl(), ps, o);
        const double F = parallel_view_factor(1, 1, 1);
        const double exact = 0.5 * kPi * F;
        EXPECT_EQ(mesh_radiosity(ps, sol, "receiver", 0), 0.0);
        EXPECT_NEAR(mesh_radiosity(ps, sol, "receiver", 5) / exact, 1.0, 4 * first_shot_sigma(sol, F));
        o.independent = true;  // the identity holds for the variant too
        Solution indep = solve(test_cl(), ps, o);
        for (std::size_t i = 0; i < sol.radiosity.size(); ++i)
            ASSERT_NEAR(sol.radiosity[i], indep.radiosity[i], 1e-5f * std::max(1.0f, std::fabs(sol.radiosity[i])));
    }
}
