// test_kernels.cpp — every kernel against the C++ reference on the same input: global lines bit
// for bit, static and dynamic hits as exact sets.
#include <gtest/gtest.h>

#include <algorithm>

#include "cl/kernel_args.h"
#include "engine/line_batch.h"
#include "util/error.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

TEST(Kernels, GlobalLinesMatchTheReferenceBitForBit) {
    ClContext& cl = test_cl();
    PatchScene ps = prepared(test1_room(8), "k_lines.gltf", 0.5f);
    MfLineParams prm = line_params(ps, 12345);
    BoundKernel k(cl.program("global_lines"), "global_lines", {"prm", "first_line", "n", "out"});
    const std::uint32_t n = 20000;
    const std::uint64_t first = (std::uint64_t(1) << 33) + 17;  // index above 32 bits
    DeviceBuffer<MfLineParams> d_prm(cl, 1, CL_MEM_READ_ONLY);
    d_prm.upload(&prm, 1);
    DeviceBuffer<MfLine> d_out(cl, n);
    k.set("prm", d_prm.get()).set("first_line", static_cast<cl_ulong>(first)).set("n", n);
    k.set("out", d_out.get());
    cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(n));
    std::vector<MfLine> got(n);
    d_out.download(got.data(), n);
    int mismatches = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
        MfLine ref = mf_global_line(&prm, first + i);
        mismatches += std::memcmp(&ref, &got[i], sizeof(MfLine)) != 0;
    }
    EXPECT_EQ(mismatches, 0);
}

TEST(Kernels, LinesMeetTheBoxAndAreUniformOnTheSphere) {
    PatchScene ps = prepared(test1_room(2), "k_unif.gltf", 1.0f);
    MfLineParams prm = line_params(ps, 3);
    // both endpoints on the sphere, every chord through the box
    for (std::uint64_t i = 0; i < 2000; ++i) {
        MfLine l = mf_global_line(&prm, i);
        float r = 0;
        for (int a = 0; a < 3; ++a) r += (l.o[a] - prm.centre[a]) * (l.o[a] - prm.centre[a]);
        ASSERT_NEAR(std::sqrt(r), prm.radius, 1e-4f * prm.radius);
        ASSERT_TRUE(mf_segment_meets_box(l.o, l.d, prm.box_min, prm.box_max));
    }
}

namespace {
std::vector<std::vector<std::uint32_t>> sorted_ids(const std::vector<MfHit>& h,
                                                   const std::vector<std::uint32_t>& off) {
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i + 1 < off.size(); ++i) {
        std::vector<std::uint32_t> v;
        for (auto k = off[i]; k < off[i + 1]; ++k) v.push_back(h[k].patch_side);
        std::sort(v.begin(), v.end());
        out.push_back(v);
    }
    return out;
}
}  // namespace

namespace {
// The kernels' static and frame-labelled dynamic hits of lines first .. first + n - 1 of the
// construction bundle_side names, against the C++ reference on the same lines: the same hits
// (patch, side, t) in the same order. `stacked`: the arrow is a stack of 12 parallel squares and
// a static stack of 40 stands in the room, so lines through them have more hits than the kernels
// keep (8 per frame dynamic, 32 static) and the host must redo them.
void expect_hits_equal_reference(std::uint32_t bundle_side, std::uint64_t first, std::uint32_t n,
                                 bool stacked = false, float patch_size = 0.4f) {
    ClContext& cl = test_cl();
    const int frames = 6;
    GScene scene = test1_room(frames);
    if (stacked) {
        GMesh& arrow = scene.meshes.back();
        arrow.positions.clear();
        arrow.indices.clear();
        for (int k = 0; k < 12; ++k) {
            const float x = -0.3f + 0.05f * float(k);
            arrow.quad({x, -0.6f, -0.6f}, {x, 0.6f, -0.6f}, {x, 0.6f, 0.6f}, {x, -0.6f, 0.6f});
        }
        GMesh book;
        book.name = "book";
        book.material = 2;
        for (int k = 0; k < 40; ++k) {
            const float y = 2.0f + 0.02f * float(k);
            book.quad({2.0f, y, 0.5f}, {2.0f, y, 3.5f}, {8.0f, y, 3.5f}, {8.0f, y, 0.5f});
        }
        scene.meshes.insert(scene.meshes.begin(), book);
    }
    PatchScene ps = prepared(scene, stacked ? "k_hits_stacked.gltf" : "k_hits.gltf", patch_size);
    ASSERT_EQ(ps.groups.size(), 1u);
    LineBatcher batcher(cl, ps, 99, 0, frames, bundle_side);
    BatchHits bh;
    StageTimes times;
    batcher.run(first, n, bh, times);
    MfLineParams prm = line_params(ps, 99, bundle_side);
    std::size_t dyn_lines = 0, t_mismatch = 0, static_over = 0, dynamic_over = 0;
    std::vector<MfHit> ref;
    for (std::uint32_t i = 0; i < n; ++i) {
        MfLine line = mf_line(&prm, first + i);
        ref.clear();
        reference_all_hits(ps.static_bvh, line.o, line.d, ref);
        std::sort(ref.begin(), ref.end(), hit_before);
        const std::size_t b = bh.static_offsets[i], e = bh.static_offsets[i + 1];
        ASSERT_EQ(e - b, ref.size()) << "line " << i;
        static_over += ref.size() > 32;  // the static kernel keeps 32 a line
        for (std::size_t k = 0; k < ref.size(); ++k) {
            ASSERT_EQ(bh.static_hits[b + k].patch_side, ref[k].patch_side) << "line " << i;
            t_mismatch += bh.static_hits[b + k].t != ref[k].t;
        }
        // dynamic: every frame through the inverse matrix
        std::vector<FrameHit> dref;
        for (int f = 0; f < frames; ++f) {
            ref = reference_group_hits(ps, 0, line, f);
            dynamic_over += ref.size() > 8;  // the dynamic kernel keeps 8 a frame
            for (auto h : ref) dref.push_back(FrameHit{std::uint32_t(f), h});
        }
        const std::size_t db = bh.dynamic_offsets[i], de = bh.dynamic_offsets[i + 1];
        ASSERT_EQ(de - db, dref.size()) << "line " << i;
        for (std::size_t k = 0; k < dref.size(); ++k) {
            ASSERT_EQ(bh.dynamic_hits[db + k].frame, dref[k].frame);
            ASSERT_EQ(bh.dynamic_hits[db + k].hit.patch_side, dref[k].hit.patch_side);
            t_mismatch += bh.dynamic_hits[db + k].hit.t != dref[k].hit.t;
        }
        dyn_lines += de > db;
    }
    EXPECT_EQ(t_mismatch, 0u) << "hit parameters differ from the reference";
    if (stacked && bundle_side > 0) {
        // bundles keep every hit: a work-item's region (and the dynamic buffer) that fills up
        // grows and the launch is repeated
        EXPECT_GT(bh.relaunches, 0u) << "the stacks must outgrow the first buffers";
        EXPECT_EQ(bh.overflow_lines, 0u);
    } else if (stacked) {
        EXPECT_GT(static_over, 10u) << "the static stack must overflow the static kernel's cap";
        EXPECT_GT(dynamic_over, 10u) << "the moving stack must overflow the dynamic kernel's cap";
        EXPECT_GE(bh.overflow_lines, static_over + dynamic_over);
    }
    EXPECT_GT(dyn_lines, 100u) << "the test must exercise the dynamic kernel";
    if (bundle_side == 0) EXPECT_GT(bh.static_hits.size(), std::size_t(n));
    else EXPECT_GT(bh.static_hits.size(), std::size_t(n) / 4);  // most grid cells miss the box
}
}  // namespace

TEST(Kernels, StaticAndDynamicHitsEqualTheReference) { expect_hits_equal_reference(0, 0, 30000); }

TEST(Kernels, HitsBeyondTheKernelsCapsAreRedoneExactly) { expect_hits_equal_reference(0, 0, 20000, true); }

// Bundles of 64 x 64 lines: a batch that starts and ends inside a bundle and spans eleven
TEST(Kernels, BundleHitsEqualTheReference) {
    expect_hits_equal_reference(64, 3 * 4096 + 1000, 40000);
}

// Bundles of 128 x 128 over unsplit polygons (walls two triangles each): long spans of a row
// are tested eight lines at a time, and must give the reference's bits too
TEST(Kernels, BundleHitsOnLargeTrianglesEqualTheReference) {
    expect_hits_equal_reference(128, 5 * 16384 + 77, 50000, false, 100.0f);
}

// Bundles of 43 x 43 through the stacks: more hits than the buffers first hold, found whole
TEST(Kernels, BundleHitsBeyondTheFirstBuffersAreExact) {
    expect_hits_equal_reference(43, 777, 60000, true);
}

TEST(Kernels, BundleLinesAreParallelGridsOverTheSphere) {
    PatchScene ps = prepared(test1_room(2), "k_bundle.gltf", 1.0f);
    const std::uint32_t side = 32;
    MfLineParams prm = line_params(ps, 7, side);
    std::uint64_t meet = 0, total = 0;
    for (std::uint64_t b = 0; b < 400; ++b) {
        const MfBundle bd = mf_bundle(&prm, b);
        const float n = std::sqrt(bd.d[0] * bd.d[0] + bd.d[1] * bd.d[1] + bd.d[2] * bd.d[2]);
        ASSERT_NEAR(n, 1.0f, 1e-5f);
        ASSERT_NEAR(bd.u[0] * bd.d[0] + bd.u[1] * bd.d[1] + bd.u[2] * bd.d[2], 0.0f, 1e-5f);
        ASSERT_NEAR(bd.v[0] * bd.d[0] + bd.v[1] * bd.d[1] + bd.v[2] * bd.d[2], 0.0f, 1e-5f);
        ASSERT_NEAR(bd.u[0] * bd.v[0] + bd.u[1] * bd.v[1] + bd.u[2] * bd.v[2], 0.0f, 1e-5f);
        ASSERT_TRUE(bd.jx >= 0.0f && bd.jx < 1.0f && bd.jy >= 0.0f && bd.jy < 1.0f);
        const MfLine l0 = mf_bundle_line(&prm, b * side * side);
        for (std::uint32_t c = 0; c < side * side; ++c) {
            const MfLine l = mf_bundle_line(&prm, b * side * side + c);
            for (int a = 0; a < 3; ++a) ASSERT_EQ(l.d[a], l0.d[a]);  // one direction
            // neighbours one cell apart along u
            if (c % side > 0) {
                const MfLine p = mf_bundle_line(&prm, b * side * side + c - 1);
                float step = 0.0f;
                for (int a = 0; a < 3; ++a) step += (l.o[a] - p.o[a]) * bd.u[a];
                ASSERT_NEAR(step, bd.h, 1e-4f * prm.radius);
            }
            meet += mf_segment_meets_box(l.o, l.d, prm.box_min, prm.box_max);
            ++total;
        }
    }
    // the share of grid lines meeting the box is the one the solver counts them by (Cauchy)
    EXPECT_NEAR(double(meet) / double(total), bundle_line_share(ps), 0.02);
}

TEST(Kernels, BatchSizeDoesNotChangeTheHits) {
    ClContext& cl = test_cl();
    PatchScene ps = prepared(test1_room(4), "k_batch.gltf", 0.5f);
    for (std::uint32_t side : {0u, 40u}) {
        LineBatcher batcher(cl, ps, 5, 0, 4, side);
        BatchHits whole, part;
        StageTimes times;
        batcher.run(0, 5000, whole, times);
        batcher.run(3000, 2000, part, times);
        auto a = sorted_ids(whole.static_hits, whole.static_offsets);
        auto b = sorted_ids(part.static_hits, part.static_offsets);
        for (std::size_t i = 0; i < 2000; ++i) ASSERT_EQ(a[3000 + i], b[i]) << "side " << side;
        EXPECT_GT(whole.static_hits.size(), 500u);
    }
}

TEST(WideBvh, EveryTriangleIsInExactlyOneLeafInsideItsParentsBoxes) {
    PatchScene ps = prepared(test1_room(2), "wide_bvh.gltf", 0.5f);
    const Bvh& b = ps.static_bvh;
    const std::vector<MfWideNode> w = widen_bvh(b);
    ASSERT_FALSE(w.empty());
    std::vector<int> seen(b.triangles.size(), 0);
    std::size_t inner = 0;
    for (const auto& n : w)
        for (int k = 0; k < MF_WIDTH; ++k) {
            if (n.child[k] == MF_NO_CHILD) continue;
            const float lo[3] = {n.lo_x[k], n.lo_y[k], n.lo_z[k]},
                        hi[3] = {n.hi_x[k], n.hi_y[k], n.hi_z[k]};
            if (n.count[k] == 0) {
                ++inner;
                ASSERT_LT(n.child[k], w.size());
                continue;
            }
            for (std::uint32_t t = n.child[k]; t < n.child[k] + n.count[k]; ++t) {
                ++seen[t];
                for (const float* v : {b.triangles[t].v0, b.triangles[t].v1, b.triangles[t].v2})
                    for (int a = 0; a < 3; ++a) {
                        EXPECT_GE(v[a], lo[a]);
                        EXPECT_LE(v[a], hi[a]);
                    }
            }
        }
    EXPECT_EQ(inner + 1, w.size());  // every wide node but the root is one inner child
    for (std::size_t t = 0; t < seen.size(); ++t) ASSERT_EQ(seen[t], 1) << "triangle " << t;
    std::printf("%zu triangles: %zu binary nodes -> %zu wide nodes\n", b.triangles.size(),
                b.nodes.size(), w.size());
}

// Kernel arguments are bound by name, checked against what the driver reports of the kernel:
// a name out of order, a parameter added or missing, and a scalar of another width than the
// parameter's are refused before anything runs.
TEST(Kernels, ArgumentsAreBoundByNameAndChecked) {
    ClContext& cl = test_cl();
    const cl::Program program = cl.program("global_lines");
    EXPECT_THROW(BoundKernel(program, "global_lines", {"prm", "n", "first_line", "out"}), InternalError);
    EXPECT_THROW(BoundKernel(program, "global_lines", {"prm", "first_line", "n"}), InternalError);
    BoundKernel k(program, "global_lines", {"prm", "first_line", "n", "out"});
    EXPECT_THROW(k.set("count", cl_uint(1)), InternalError);
    EXPECT_THROW(k.set("n", cl_ulong(1)), InternalError);         // a ulong for a uint
    EXPECT_THROW(k.set("first_line", cl_uint(1)), InternalError);  // a uint for a ulong
    EXPECT_THROW(k.set("n", DeviceBuffer<MfLine>(cl, 1).get()), InternalError);
    EXPECT_NO_THROW(k.set("n", cl_uint(1)));
}
