// contact_refine.cpp — coverage sampled at nine points of a patch by short segments along its
// normal, and the midpoint cut of quads and triangles.
#include "engine/contact_refine.h"

#include <algorithm>
#include <array>
#include <limits>
#include <thread>

#include "util/cpus.h"
#include "util/error.h"
#include "util/parallel.h"

namespace mflm {
namespace {

// The segment of point p along n (side +1 or -1) that looks for a surface within the gap: it
// starts a thousandth of the gap off the plane, so the patch's own plane is not met.
struct GapSegment {
    float o[3], d[3];
};
GapSegment gap_segment(const ContactTest& t, glm::vec3 p, glm::vec3 n) {
    const glm::vec3 o = p + n * (1e-3f * t.gap), d = n * t.gap;
    return {{o.x, o.y, o.z}, {d.x, d.y, d.z}};
}

// The region around the segments of the points `pts` along v: their box, cut by the slab of
// their ends along v, each widened by a rounding. The slab begins a thousandth of the gap off
// the patch, so the patch's own plane and the surfaces behind it are out.
BoxSlab gap_region(const ContactTest& t, const std::vector<glm::vec3>& pts, glm::vec3 v) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    float a_lo = std::numeric_limits<float>::max(), a_hi = -a_lo;
    const glm::vec3 ref = pts[0];
    for (const glm::vec3& p : pts)
        for (float s : {1e-3f, 1.001f}) {
            const glm::vec3 e = p + v * (s * t.gap);
            lo = glm::min(lo, e);
            hi = glm::max(hi, e);
            a_lo = std::min(a_lo, glm::dot(e - ref, v));
            a_hi = std::max(a_hi, glm::dot(e - ref, v));
        }
    const glm::vec3 pad = 1e-6f * glm::max(glm::abs(lo), glm::abs(hi)) + glm::vec3(1e-30f);
    // the ends' rounding, and the triangle test's, are a few ulps of the coordinates
    const float a_pad = std::max({pad.x, pad.y, pad.z});
    BoxSlab r;
    for (int a = 0; a < 3; ++a) {
        r.bmin[a] = lo[a] - pad[a];
        r.bmax[a] = hi[a] + pad[a];
        r.ref[a] = ref[a];
        r.v[a] = v[a];
    }
    r.lo = a_lo - a_pad;
    r.hi = a_hi + a_pad;
    return r;
}

// How many of the points' segments along v hit a surface, or -1 when no surface may meet their
// region (an open side known by one query instead of a walk per point). The triangles that may
// are found by one walk and each segment is tested against them alone -- a segment in the
// region hits only those -- with the hierarchy's own triangle test. (A walk per segment, as this
// once was, also missed a triangle whose edge the segment touches where the segment lies in a
// box's face: 0 times the infinite reciprocal of its zero direction.)
int points_covered(const ContactTest& t, const std::vector<glm::vec3>& pts, glm::vec3 v,
                   std::vector<std::uint32_t>& near) {
    near.clear();
    triangles_may_meet(*t.wide, t.surfaces->triangles, gap_region(t, pts, v), near);
    if (near.empty()) return -1;
    int hit = 0;
    for (const glm::vec3& p : pts) {
        const GapSegment s = gap_segment(t, p, v);
        const MfLinePrep lp = mf_prepare_line(s.o, s.d);
        for (std::uint32_t i : near) {
            const MfTriangle& tr = t.surfaces->triangles[i];
            float th, bary[2];
            int front;
            if (mf_intersect_triangle(&lp, tr.v0, tr.v1, tr.v2, &th, &front, bary)) {
                ++hit;
                break;
            }
        }
    }
    return hit;
}

// Per side (front, then back when both count): kOpen, kCovered all over, or kMixed -- over nine
// points (corners and edge midpoints moved 1% toward the centre, and the centre).
std::array<std::uint8_t, 2> coverage(const ContactTest& t, const PatchPolygon& q, bool both_sides,
                                     std::vector<std::uint32_t>& near) {
    glm::vec3 c(0.0f);
    for (int k = 0; k < q.n_corners; ++k) c += q.corners[std::size_t(k)];
    c /= float(q.n_corners);
    std::vector<glm::vec3> pts{c};
    for (int k = 0; k < q.n_corners; ++k) {
        const glm::vec3 a = q.corners[std::size_t(k)], b = q.corners[std::size_t((k + 1) % q.n_corners)];
        pts.push_back(a + 0.01f * (c - a));
        const glm::vec3 m = 0.5f * (a + b);
        pts.push_back(m + 0.01f * (c - m));
    }
    const glm::vec3 n = patch_normal(q);
    std::array<std::uint8_t, 2> out{kOpen, kOpen};
    for (int side = 0; side < (both_sides ? 2 : 1); ++side) {
        const int hit = points_covered(t, pts, side == 0 ? n : -n, near);
        out[std::size_t(side)] = hit <= 0 ? kOpen : hit == int(pts.size()) ? kCovered : kMixed;
    }
    return out;
}

// The four pieces of a midpoint cut.
void cut_in_four(const PatchPolygon& q, std::vector<PatchPolygon>& out) {
    auto mid = [&](int a, int b, glm::vec3* p, glm::vec2* uv) {
        *p = 0.5f * (q.corners[std::size_t(a)] + q.corners[std::size_t(b)]);
        *uv = 0.5f * (q.uv[std::size_t(a)] + q.uv[std::size_t(b)]);
    };
    auto piece = [&](std::initializer_list<std::pair<glm::vec3, glm::vec2>> cs) {
        PatchPolygon r;
        r.n_corners = int(cs.size());
        r.source_polygon = q.source_polygon;
        std::size_t k = 0;
        for (const auto& [p, uv] : cs) {
            r.corners[k] = p;
            r.uv[k++] = uv;
        }
        out.push_back(r);
    };
    const auto& P = q.corners;
    const auto& U = q.uv;
    if (q.n_corners == 3) {
        glm::vec3 m01, m12, m20;
        glm::vec2 u01, u12, u20;
        mid(0, 1, &m01, &u01);
        mid(1, 2, &m12, &u12);
        mid(2, 0, &m20, &u20);
        piece({{P[0], U[0]}, {m01, u01}, {m20, u20}});
        piece({{m01, u01}, {P[1], U[1]}, {m12, u12}});
        piece({{m20, u20}, {m12, u12}, {P[2], U[2]}});
        piece({{m01, u01}, {m12, u12}, {m20, u20}});
        return;
    }
    glm::vec3 m01, m12, m23, m30;
    glm::vec2 u01, u12, u23, u30;
    mid(0, 1, &m01, &u01);
    mid(1, 2, &m12, &u12);
    mid(2, 3, &m23, &u23);
    mid(3, 0, &m30, &u30);
    const glm::vec3 c = 0.25f * (P[0] + P[1] + P[2] + P[3]);
    const glm::vec2 uc = 0.25f * (U[0] + U[1] + U[2] + U[3]);
    piece({{P[0], U[0]}, {m01, u01}, {c, uc}, {m30, u30}});
    piece({{m01, u01}, {P[1], U[1]}, {m12, u12}, {c, uc}});
    piece({{c, uc}, {m12, u12}, {P[2], U[2]}, {m23, u23}});
    piece({{m30, u30}, {c, uc}, {m23, u23}, {P[3], U[3]}});
}

void refine(const PatchPolygon& q, std::uint32_t parent, std::uint16_t path, const ContactTest& t,
            bool both_sides, int levels, RefinedPolygons& out, std::size_t& splits,
            std::vector<std::uint32_t>& near) {
    const std::array<std::uint8_t, 2> c = coverage(t, q, both_sides, near);
    if (levels <= 0 || (c[0] != kMixed && c[1] != kMixed)) {
        out.polys.push_back(q);
        out.cover.push_back(std::uint8_t(c[0] | (c[1] << 2)));
        out.parent.push_back(parent);
        out.path.push_back(path);
        return;
    }
    ++splits;
    std::vector<PatchPolygon> pieces;
    cut_in_four(q, pieces);
    const int depth = cut_depth(path);
    for (std::size_t k = 0; k < pieces.size(); ++k) {
        const auto deeper = static_cast<std::uint16_t>(((path & ~7) | (k << (3 + 2 * depth))) | (depth + 1));
        refine(pieces[k], parent, deeper, t, both_sides, levels - 1, out, splits, near);
    }
}

}  // namespace

RefinedPolygons refine_contacts(const std::vector<PatchPolygon>& polys, const ContactTest& test,
                                bool both_sides, int levels, ContactStats* stats) {
    RefinedPolygons out;
    if (!test.surfaces || !test.wide || test.surfaces->nodes.empty() || !(test.gap > 0.0f) || levels <= 0) {
        out.polys = polys;
        out.cover.assign(polys.size(), kOpen);
        out.path.assign(polys.size(), 0);
        for (std::size_t i = 0; i < polys.size(); ++i) out.parent.push_back(std::uint32_t(i));
        return out;
    }
    MFLM_CHECK(levels <= 6, "contact levels " << levels);  // a piece's path holds six cuts
    // the polygons in contiguous runs, one a thread, joined in order: the same pieces for any
    // number of threads
    const std::size_t T = polys.size() < 4096 ? 1 : std::size_t(std::min(8, usable_cpus()));
    std::vector<RefinedPolygons> part(T);
    std::vector<std::size_t> splits(T, 0);
    run_on_threads(int(T), [&](int t) {
        const std::size_t k = std::size_t(t);
        std::vector<std::uint32_t> near;
        for (std::size_t i = polys.size() * k / T; i < polys.size() * (k + 1) / T; ++i)
            refine(polys[i], std::uint32_t(i), 0, test, both_sides, levels, part[k], splits[k], near);
    });
    out.polys.reserve(polys.size());
    for (std::size_t t = 0; t < T; ++t) {
        out.polys.insert(out.polys.end(), part[t].polys.begin(), part[t].polys.end());
        out.cover.insert(out.cover.end(), part[t].cover.begin(), part[t].cover.end());
        out.parent.insert(out.parent.end(), part[t].parent.begin(), part[t].parent.end());
        out.path.insert(out.path.end(), part[t].path.begin(), part[t].path.end());
        if (stats) stats->split += splits[t];
    }
    return out;
}

}  // namespace mflm
