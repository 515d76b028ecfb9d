// test_estimators.cpp — every pair of estimators the engine has (first shot on and off, global
// multi-path and Jacobi transfer, lines through the sphere and parallel bundles) agrees on every
// mesh of every scene of data/, as given and with every face made double-sided (as Blender's
// exporter writes) and then every winding flipped too (walls whose fronts face out, met from
// behind through their other side).
//
// Each estimator is solved with S independent seeds; a mesh's estimate is the mean of the seeds'
// mesh means and its standard error their spread / sqrt(S), so correlated patch errors (bundles)
// are counted as they are. Two estimators agree when they differ by at most 4 combined standard
// errors; with S = 24 seeds the Student tail at 4 is about 3e-4 a comparison.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

struct Estimator {
    const char* name;
    double first_shot;
    TransferRule transfer;
    LineSource lines_from;
};

const Estimator kBaseline{"sphere, multi-path, first shot", 1.0, TransferRule::MultiPath,
                          LineSource::Sphere};
const Estimator kOthers[] = {
    {"no first shot", 0.0, TransferRule::MultiPath, LineSource::Sphere},
    {"jacobi", 1.0, TransferRule::Jacobi, LineSource::Sphere},
    {"bundles", 1.0, TransferRule::MultiPath, LineSource::Bundles},
};

enum class Variant { AsGiven, DoubleSided, DoubleSidedFlipped };
const char* variant_name(Variant v) {
    return v == Variant::AsGiven ? "as given"
           : v == Variant::DoubleSided ? "double-sided" : "double-sided, flipped";
}

void apply_variant(Scene& scene, Variant v) {
    if (v == Variant::AsGiven) return;
    for (auto& m : scene.materials) m.double_sided = true;
    scene.materials.push_back(Material{});  // the default material of primitives without one
    scene.materials.back().double_sided = true;
    for (auto& mesh : scene.meshes)
        for (auto& prim : mesh.primitives) {
            if (prim.material < 0) prim.material = int(scene.materials.size()) - 1;
            if (v == Variant::DoubleSidedFlipped)
                for (std::size_t k = 0; k + 2 < prim.indices.size(); k += 3)
                    std::swap(prim.indices[k + 1], prim.indices[k + 2]);
        }
}

// per mesh and frame: mean and standard error of the mesh's mean B (channels summed)
struct MeshEstimate {
    std::vector<double> mean, stderr_;
};

std::vector<MeshEstimate> estimate(const PatchScene& ps, const Estimator& e, int seeds,
                                   std::uint64_t lines) {
    const int k = ps.frames.count();
    std::vector<std::vector<double>> sum(ps.meshes.size(), std::vector<double>(k, 0.0)),
        sumsq = sum;
    for (int s = 0; s < seeds; ++s) {
        SolveOptions o;
        o.lines = lines;
        o.seed = 1000 + std::uint64_t(s);
        o.first_shot = e.first_shot;
        o.transfer = e.transfer;
        o.lines_from = e.lines_from;
        o.error_batches = 1;
        Solution sol = solve(test_cl(), ps, o);
        for (std::size_t m = 0; m < ps.meshes.size(); ++m)
            for (int f = 0; f < k; ++f) {
                double v = 0.0;
                for (int c = 0; c < 3; ++c) v += mesh_radiosity(ps, sol, ps.meshes[m].name, f, c);
                sum[m][f] += v;
                sumsq[m][f] += v * v;
            }
    }
    std::vector<MeshEstimate> out(ps.meshes.size());
    for (std::size_t m = 0; m < ps.meshes.size(); ++m)
        for (int f = 0; f < k; ++f) {
            const double mean = sum[m][f] / seeds;
            const double var = std::max(0.0, (sumsq[m][f] - seeds * mean * mean) / (seeds - 1));
            out[m].mean.push_back(mean);
            out[m].stderr_.push_back(std::sqrt(var / seeds));
        }
    return out;
}

// Compares every other estimator with the baseline on every mesh and frame of ps; returns the
// number of disagreements (printed).
int compare_estimators(const PatchScene& ps, const std::string& label, int seeds,
                       std::uint64_t lines) {
    const auto base = estimate(ps, kBaseline, seeds, lines);
    double scene_mean = 0.0;
    for (const auto& m : base) scene_mean = std::max(scene_mean, m.mean[0]);
    int bad = 0;
    for (const auto& other : kOthers) {
        const auto got = estimate(ps, other, seeds, lines);
        double worst_z = 0.0;
        std::string worst_at;
        for (std::size_t m = 0; m < ps.meshes.size(); ++m)
            for (std::size_t f = 0; f < got[m].mean.size(); ++f) {
                const double a = base[m].mean[f], b = got[m].mean[f];
                const double se = std::hypot(base[m].stderr_[f], got[m].stderr_[f]);
                // exact estimates (an emitter that reflects nothing, a black mesh) agree to rounding
                const double floor = 1e-5 * std::max({std::fabs(a), std::fabs(b), 1e-9 * scene_mean});
                const double z = std::fabs(a - b) / std::max(se, floor);
                if (z > worst_z) {
                    worst_z = z;
                    worst_at = ps.meshes[m].name + " frame " + std::to_string(f);
                }
                if (z > 4.0) {
                    ++bad;
                    std::printf("  DISAGREE %s: %s %.6g, %s %.6g on mesh %s frame %zu (%.1f combined "
                                "standard errors)\n",
                                label.c_str(), kBaseline.name, a, other.name, b,
                                ps.meshes[m].name.c_str(), f, z);
                }
            }
        std::printf("%-40s %-16s worst %.2f standard errors (%s)\n", label.c_str(), other.name,
                    worst_z, worst_at.c_str());
    }
    return bad;
}

PatchScene prepare_variant(const std::string& path, Variant v, float patch_size) {
    Scene scene = load_gltf_scene(path);
    apply_variant(scene, v);
    FrameRange fr = default_frames(scene, 24.0f);
    fr.last = std::min(fr.last, fr.first + 1);  // two frames: moving objects are met per frame
    // patch_size 0: patches three times the default's side (a ninth as many), so that few lines
    // a chain cross each patch as often as a default solve's many lines do
    return prepare_patch_scene(scene, fr, patch_size > 0.0f ? patch_size
                                                            : 3.0f * default_patch_size(scene));
}

}  // namespace

// The Blender case: a Cornell box whose walls face out, every face double-sided, the lamp just
// under the ceiling. The first shot must find the inner side of a wall met from behind.
TEST(Estimators, FirstShotAgreesOnDoubleSidedWallsMetFromBehind) {
    const std::string path = write_temp(cornell_box(2), "est_cornell.gltf");
    for (Variant v : {Variant::DoubleSided, Variant::DoubleSidedFlipped}) {
        PatchScene ps = prepare_variant(path, v, 0.1f);
        EXPECT_EQ(compare_estimators(ps, std::string("cornell ") + variant_name(v), 24, 40000), 0);
    }
}

// Every scene of data/, in its three variants.
class EstimatorsOnData : public ::testing::TestWithParam<std::string> {};
constexpr std::size_t kMostPatchesForVariants = 10000;

TEST_P(EstimatorsOnData, AgreeOnEveryMesh) {
    const std::string path = std::string(MFLM_DATA_DIR) + "/" + GetParam();
    // a scene of over 10k patches as given is checked as given only, unless MFLM_ESTIMATORS_ALL is
    // set (its two-sided variants took two of the suite's three minutes on the 20k-triangle room;
    // the smaller scenes check them)
    const bool all = std::getenv("MFLM_ESTIMATORS_ALL") != nullptr;
    std::size_t as_given = 0;
    for (Variant v : {Variant::AsGiven, Variant::DoubleSided, Variant::DoubleSidedFlipped}) {
        if (v != Variant::AsGiven && !all && as_given > kMostPatchesForVariants) break;
        PatchScene ps = prepare_variant(path, v, 0.0f);
        if (v == Variant::AsGiven) as_given = ps.patch_count();
        // lines a chain: a few per patch, as a default solve has, but never more than a chain of
        // a default solve (125k)
        const std::uint64_t lines =
            std::clamp<std::uint64_t>(3 * ps.patch_count(), 30000, 125000);
        EXPECT_EQ(compare_estimators(ps, GetParam() + " " + variant_name(v), 16, lines), 0);
    }
}

// Every scene of data/; the 200k-triangle room (two minutes here) and the test-2 plane's middle
// speeds only with MFLM_ESTIMATORS_ALL=1 (scripts/estimator_agreement.sh).
std::vector<std::string> data_scenes() {
    std::vector<std::string> out;
    const bool all = std::getenv("MFLM_ESTIMATORS_ALL") != nullptr;
    for (const auto& e : std::filesystem::directory_iterator(MFLM_DATA_DIR)) {
        const std::string ext = e.path().extension().string();
        const std::string name = e.path().filename().string();
        if (!all && name == "furnished_room_200k.glb") continue;
        // the paper's test-2 plane at four speeds: the slowest and the fastest stand for the others
        if (!all && (name == "test2_plane_0.08.gltf" || name == "test2_plane_0.2.gltf")) continue;
        if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) out.push_back(name);
    }
    std::sort(out.begin(), out.end());
    return out;
}

INSTANTIATE_TEST_SUITE_P(Data, EstimatorsOnData, ::testing::ValuesIn(data_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                             std::string n = info.param;
                             for (auto& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });
