// test_bvh.cpp — the hierarchy built on several threads is the one-thread hierarchy, and the
// region query lists every triangle a segment inside the region can hit, and the SAH split
// separates what lies apart; lines lying in a box face plane find every hit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>

#include "accel/bvh.h"

using namespace mflm;

namespace {

// n triangles: a soup of small ones in clusters (a furnished room's detail) and some large ones.
std::vector<MfTriangle> random_triangles(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<MfTriangle> tris(n);
    for (std::size_t i = 0; i < n; ++i) {
        const bool large = i % 2003 == 0;
        const float c[3] = {std::round(4.0f * u(rng)) + 0.3f * u(rng), 2.0f * u(rng), u(rng)};
        const float s = large ? 0.5f : 0.02f;
        float* v[3] = {tris[i].v0, tris[i].v1, tris[i].v2};
        for (float* p : v)
            for (int a = 0; a < 3; ++a) p[a] = c[a] + s * u(rng);
        tris[i].patch = std::uint32_t(i);
    }
    return tris;
}

bool same_bytes(const Bvh& a, const Bvh& b) {
    return a.nodes.size() == b.nodes.size() && a.triangles.size() == b.triangles.size() &&
           std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(MfBvhNode)) == 0 &&
           std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(MfTriangle)) == 0;
}

}  // namespace

TEST(Bvh, AnyNumberOfThreadsBuildsTheOneThreadHierarchy) {
    for (std::size_t n : {std::size_t(100), std::size_t(20000), std::size_t(70001)}) {
        const std::vector<MfTriangle> tris = random_triangles(n, unsigned(n));
        const Bvh one = build_bvh(tris, 1, 1);
        ASSERT_GT(one.nodes.size(), n);  // (one triangle a leaf: a real tree)
        for (unsigned threads : {2u, 3u, 8u, 0u}) {
            EXPECT_TRUE(same_bytes(one, build_bvh(tris, 1, threads))) << n << " triangles, " << threads << " threads";
        }
        EXPECT_TRUE(same_bytes(build_bvh(tris, 4, 1), build_bvh(tris, 4, 2))) << n << " triangles, four a leaf";
    }
}

TEST(Bvh, TheRegionQueryListsEveryTriangleASegmentInsideCanHit) {
    const std::vector<MfTriangle> tris = random_triangles(30000, 7u);
    const Bvh bvh = build_bvh(tris);
    const std::vector<MfWideNode> wide = widen_bvh(bvh);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int hits = 0, empty = 0;
    for (int q = 0; q < 400; ++q) {
        // a short segment along a random unit v, and its region (the box and slab of its ends)
        float v[3] = {u(rng), u(rng), u(rng)};
        const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        for (float& x : v) x /= len;
        const float gap = 0.05f;
        // every other one through a triangle's centre (so that some hit), the rest anywhere
        float o[3] = {4.0f * u(rng), 2.0f * u(rng), u(rng)};
        if (q % 2 == 0) {
            const MfTriangle& tr = tris[std::size_t(q) * 71 % tris.size()];
            for (int a = 0; a < 3; ++a) o[a] = (tr.v0[a] + tr.v1[a] + tr.v2[a]) / 3.0f - 0.5f * gap * v[a];
        }
        const float d[3] = {v[0] * gap, v[1] * gap, v[2] * gap};
        BoxSlab r;
        for (int a = 0; a < 3; ++a) {
            r.bmin[a] = std::min(o[a], o[a] + d[a]) - 1e-5f;
            r.bmax[a] = std::max(o[a], o[a] + d[a]) + 1e-5f;
            r.ref[a] = o[a];
            r.v[a] = v[a];
        }
        r.lo = -1e-5f;
        r.hi = gap + 1e-5f;
        std::vector<std::uint32_t> near;
        triangles_may_meet(wide, bvh.triangles, r, near);
        empty += near.empty();
        // every triangle the segment hits, found by testing them all, is listed
        const MfLinePrep lp = mf_prepare_line(o, d);
        for (std::uint32_t i = 0; i < bvh.triangles.size(); ++i) {
            const MfTriangle& tr = bvh.triangles[i];
            float t, bary[2];
            int front;
            if (!mf_intersect_triangle(&lp, tr.v0, tr.v1, tr.v2, &t, &front, bary)) continue;
            ++hits;
            EXPECT_NE(std::find(near.begin(), near.end(), i), near.end()) << "query " << q << " triangle " << i;
        }
    }
    std::printf("%d hits, %d empty regions of 400\n", hits, empty);
    EXPECT_GT(hits, 20);   // the segments do meet triangles
    EXPECT_GT(empty, 20);  // and some regions are empty
}

// The binned SAH split of a node whose bins are mostly empty: two clusters of three small
// triangles far apart, listed alternately. Each of the root's children holds one cluster (an
// empty bin once made the summed boxes infinite, no split was found and the list was cut in its
// middle: both children spanned both clusters).
TEST(Bvh, TheSplitSeparatesClustersWhenMostBinsAreEmpty) {
    std::vector<MfTriangle> tris(6);
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const float x = (i % 2 == 0 ? -5.0f : 5.0f) + 0.1f * float(i);
        const float v[3][3] = {{x, 0.0f, 0.0f}, {x + 0.05f, 0.0f, 0.0f}, {x, 0.05f, 0.0f}};
        std::memcpy(tris[i].v0, v[0], sizeof v[0]);
        std::memcpy(tris[i].v1, v[1], sizeof v[1]);
        std::memcpy(tris[i].v2, v[2], sizeof v[2]);
        tris[i].patch = std::uint32_t(i);
    }
    const Bvh bvh = build_bvh(tris);
    ASSERT_EQ(bvh.nodes[0].count, 0u);
    const MfBvhNode& a = bvh.nodes[bvh.nodes[0].child_or_first];
    const MfBvhNode& b = bvh.nodes[bvh.nodes[0].child_or_first + 1];
    EXPECT_TRUE(a.bmax[0] < 0.0f || a.bmin[0] > 0.0f) << a.bmin[0] << " .. " << a.bmax[0];
    EXPECT_TRUE(b.bmax[0] < 0.0f || b.bmin[0] > 0.0f) << b.bmin[0] << " .. " << b.bmax[0];
}

// Lines along an axis through a triangle's corner lie in the planes of the boxes above it that
// the corner bounds (a zero direction component, the origin on the plane: 0 x inf). The
// reference traversal finds every hit a loop over all the triangles finds on them (such a box
// was once dropped, and the corner's hit with it).
TEST(Bvh, LinesInABoxsFacePlaneFindEveryHit) {
    const std::vector<MfTriangle> tris = random_triangles(3000, 11);
    const Bvh bvh = build_bvh(tris);
    std::size_t lines = 0, hits = 0;
    for (std::size_t i = 0; i < tris.size(); i += 7) {
        for (int axis = 0; axis < 3; ++axis) {
            MfLine l{};
            for (int a = 0; a < 3; ++a) {
                l.o[a] = tris[i].v1[a];
                l.d[a] = 0.0f;
            }
            l.o[axis] = -10.0f;
            l.d[axis] = 20.0f;
            std::vector<MfHit> got;
            reference_all_hits(bvh, l.o, l.d, got);
            const MfLinePrep lp = mf_prepare_line(l.o, l.d);
            std::size_t want = 0;
            for (const MfTriangle& tr : tris) {
                float t, bary[2];
                int front;
                want += mf_intersect_triangle(&lp, tr.v0, tr.v1, tr.v2, &t, &front, bary) ? 1 : 0;
            }
            EXPECT_EQ(got.size(), want) << "triangle " << i << ", along axis " << axis;
            ++lines;
            hits += want;
        }
    }
    EXPECT_GT(hits, lines / 8);  // (a corner is met by about a fifth of them)
}
