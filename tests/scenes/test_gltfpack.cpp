// test_gltfpack.cpp — our scenes as a packer nobody here wrote leaves them (data/gltfpack/,
// gltfpack: EXT_meshopt_compression over KHR_mesh_quantization, each mesh's dequantization scale
// on a child of its animated node) solve to their sources' numbers; a moving node's scale is
// a world area, not a mesh-space one.
#include <gtest/gtest.h>

#include "engine/solver.h"
#include "scene/gltf_scene.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

std::string data(const std::string& name) { return std::string(MFLM_DATA_DIR) + "/" + name; }

struct Solved {
    PatchScene ps;
    Solution sol;
};

Solved solve_file(const Scene& s, std::uint64_t lines) {
    Solved out;
    out.ps = prepare_patch_scene(s, default_frames(s, 24.0f), 0.0f);
    SolveOptions o;
    o.lines = lines;
    out.sol = solve(test_cl(), out.ps, o);
    return out;
}

// Mesh by mesh in patch order (the packer renames them), frame by frame: the same patches and
// the same mean radiosity to `tol` (the lines are the same, so is their noise).
void expect_same_light(const Solved& a, const Solved& b, double tol, const std::string& what) {
    ASSERT_EQ(a.ps.meshes.size(), b.ps.meshes.size()) << what;
    ASSERT_EQ(a.ps.frames.count(), b.ps.frames.count()) << what;
    for (std::size_t m = 0; m < a.ps.meshes.size(); ++m) {
        const MeshPatches& ma = a.ps.meshes[m];
        const MeshPatches& mb = b.ps.meshes[m];
        ASSERT_EQ(ma.count, mb.count) << what << " mesh " << ma.name;
        double area_a = 0, area_b = 0;
        for (std::uint32_t p = 0; p < ma.count; ++p) {
            area_a += a.ps.area[ma.first + p];
            area_b += b.ps.area[mb.first + p];
        }
        EXPECT_NEAR(area_b / area_a, 1.0, 1e-3) << what << " mesh " << ma.name;
        for (int f = 0; f < a.ps.frames.count(); ++f) {
            const double ra = mesh_radiosity(a.ps, a.sol, ma.name, f);
            const double rb = mesh_radiosity(b.ps, b.sol, mb.name, f);
            EXPECT_NEAR(rb, ra, tol * std::max(ra, 1e-3)) << what << " mesh " << ma.name << " frame " << f;
        }
    }
}

}  // namespace

TEST(Gltfpack, CompressedQuantizedCopiesSolveAsTheirSources) {
    for (const auto& [packed, source] : {std::pair{"gltfpack/sliding_plate.glb", "sliding_plate.gltf"},
                                         std::pair{"gltfpack/blender_cornell.glb", "blender_cornell.glb"}}) {
        const Scene a = load_gltf_scene(data(source));
        const Scene b = load_gltf_scene(data(packed));
        expect_same_light(solve_file(a, 100000), solve_file(b, 100000), 0.01, packed);
    }
}

// The sliding plate's mesh shrunk by half under a node scaled by two: the same world, the same
// light (before, the moving plate's patches kept their mesh-space areas, a quarter of the
// world's, and read four times too dark). A scale that changes over the frames is named.
TEST(Gltfpack, ScaledMovingNodesKeepWorldAreas) {
    const Scene a = load_gltf_scene(data("sliding_plate.gltf"));
    Scene b = a;
    for (Node& n : b.nodes) {
        if (n.name != "plate") continue;
        for (auto& prim : b.meshes[std::size_t(n.mesh)].primitives)
            for (auto& p : prim.positions) p *= 0.5f;
        n.scale *= 2.0;
    }
    expect_same_light(solve_file(a, 50000), solve_file(b, 50000), 0.01, "scaled plate");

    Channel grow;
    for (std::size_t n = 0; n < b.nodes.size(); ++n)
        if (b.nodes[n].name == "plate") grow.node = int(n);
    grow.path = Path::Scale;
    grow.times = {0.0f, 0.5f};
    grow.values = {glm::vec4(2, 2, 2, 0), glm::vec4(2.5f, 2.5f, 2.5f, 0)};
    b.channels.push_back(grow);
    std::vector<std::string> warnings;
    prepare_patch_scene(b, default_frames(b, 24.0f), 0.0f, &warnings);
    bool named = false;
    for (const auto& w : warnings) named |= w.find("'plate' changes its scale") != std::string::npos;
    EXPECT_TRUE(named);
}
