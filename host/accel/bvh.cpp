// bvh.cpp — binned SAH build (16 bins per axis, large subtrees on threads of their own), the
// recursive all-hits reference traversal and the region query of the contact test.
#include "accel/bvh.h"

#include "shared/polygon_grid.h"
#include "util/cpus.h"

#include <functional>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>
#include <future>
#include <system_error>
#include <thread>

namespace mflm {
namespace {

struct Box {
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX};
    float hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    void grow(const float p[3]) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[a]);
            hi[a] = std::max(hi[a], p[a]);
        }
    }
    // the union (an empty box, lo > hi, adds nothing)
    void grow(const Box& b) {
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], b.lo[a]);
            hi[a] = std::max(hi[a], b.hi[a]);
        }
    }
    float area() const {
        if (lo[0] > hi[0]) return 0.0f;
        float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        return 2.0f * (dx * dy + dy * dz + dz * dx);
    }
};

struct Builder {
    const std::vector<MfTriangle>& tris;
    std::vector<Box> boxes;
    std::vector<float> centroid;  // 3 per triangle
    std::vector<unsigned> order;
    unsigned max_leaf;

    Box bounds(unsigned first, unsigned count) const {
        Box b;
        for (unsigned k = first; k < first + count; ++k) b.grow(boxes[order[k]]);
        return b;
    }

    void set_box(MfBvhNode& n, const Box& b) {
        for (int a = 0; a < 3; ++a) {
            n.bmin[a] = b.lo[a];
            n.bmax[a] = b.hi[a];
        }
    }

    // Splits node `ni` of `nodes`, covering order[first, first + count); `spawn` more levels
    // build their second child on a thread of its own.
    void split(std::vector<MfBvhNode>& nodes, unsigned ni, unsigned first, unsigned count, int depth, int spawn) {
        Box box = bounds(first, count);
        set_box(nodes[ni], box);
        nodes[ni].child_or_first = first;
        nodes[ni].count = count;
        if (count <= max_leaf || depth >= MF_BVH_STACK / 2 - 2) return;
        Box cbox;
        for (unsigned k = first; k < first + count; ++k) cbox.grow(&centroid[3 * order[k]]);
        constexpr int B = 16;
        float best_cost = FLT_MAX;
        int best_axis = -1, best_bin = -1;
        for (int a = 0; a < 3; ++a) {
            float ext = cbox.hi[a] - cbox.lo[a];
            if (!(ext > 0.0f)) continue;
            Box bin_box[B];
            unsigned bin_n[B] = {};
            for (unsigned k = first; k < first + count; ++k) {
                int b = std::min(B - 1, int((centroid[3 * order[k] + a] - cbox.lo[a]) / ext * B));
                bin_box[b].grow(boxes[order[k]]);
                ++bin_n[b];
            }
            float right_area[B];
            unsigned right_n[B];
            Box acc;
            unsigned n = 0;
            for (int b = B - 1; b > 0; --b) {
                acc.grow(bin_box[b]);
                n += bin_n[b];
                right_area[b] = acc.area();
                right_n[b] = n;
            }
            Box left;
            unsigned ln = 0;
            for (int b = 0; b < B - 1; ++b) {
                left.grow(bin_box[b]);
                ln += bin_n[b];
                if (ln == 0 || right_n[b + 1] == 0) continue;
                float cost = left.area() * float(ln) + right_area[b + 1] * float(right_n[b + 1]);
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = a;
                    best_bin = b;
                }
            }
        }
        unsigned mid;
        if (best_axis < 0) {
            // every centroid equal: split in the middle of the list
            mid = first + count / 2;
        } else {
            float ext = cbox.hi[best_axis] - cbox.lo[best_axis];
            auto it = std::partition(order.begin() + first, order.begin() + first + count,
                                     [&](unsigned t) {
                                         int b = std::min(
                                             B - 1, int((centroid[3 * t + best_axis] -
                                                         cbox.lo[best_axis]) / ext * B));
                                         return b <= best_bin;
                                     });
            mid = static_cast<unsigned>(it - order.begin());
            float leaf_cost = box.area() * float(count);
            if (best_cost >= leaf_cost && count <= 2 * max_leaf) return;
        }
        const auto left = static_cast<unsigned>(nodes.size());
        nodes.push_back(MfBvhNode{});
        nodes.push_back(MfBvhNode{});
        nodes[ni].child_or_first = left;
        nodes[ni].count = 0;
        if (spawn <= 0 || count < kParallelBuild) {
            split(nodes, left, first, mid - first, depth + 1, 0);
            split(nodes, left + 1, mid, first + count - mid, depth + 1, 0);
            return;
        }
        // the two subtrees apart (their ranges of `order` are disjoint), then laid out as the
        // one-thread build lays them: the pair, the first's descendants, the second's
        // (a future: what either side throws reaches the caller once both are done; no thread to
        // be had, the second is built here too)
        std::vector<MfBvhNode> a(1), b(1);
        std::future<void> second;
        try {
            second = std::async(std::launch::async, [&] { split(b, 0, mid, first + count - mid, depth + 1, spawn - 1); });
        } catch (const std::system_error&) {
            split(b, 0, mid, first + count - mid, depth + 1, 0);
        }
        split(a, 0, first, mid - first, depth + 1, spawn - 1);
        if (second.valid()) second.get();
        place(a, nodes, left);
        place(b, nodes, left + 1);
    }

    // Puts a subtree built on its own (its root sub[0]) at nodes[at] and its descendants at the
    // end of `nodes`, in their order.
    static void place(const std::vector<MfBvhNode>& sub, std::vector<MfBvhNode>& nodes, unsigned at) {
        const auto base = static_cast<unsigned>(nodes.size()) - 1u;  // sub[j] goes to base + j, j > 0
        auto moved = [&](MfBvhNode n) {
            if (n.count == 0) n.child_or_first += base;
            return n;
        };
        nodes[at] = moved(sub[0]);
        for (std::size_t j = 1; j < sub.size(); ++j) nodes.push_back(moved(sub[j]));
    }

    // Below this many triangles a subtree is built on the thread that reached it.
    static constexpr unsigned kParallelBuild = 8192;
};

void reference_node(const Bvh& bvh, unsigned ni, const MfLinePrep& lp, const float o[3],
                    const float inv_d[3], std::vector<MfHit>& out) {
    const MfBvhNode& n = bvh.nodes[ni];
    if (!mf_line_meets_node(o, inv_d, n.bmin, n.bmax)) return;
    if (n.count == 0) {
        reference_node(bvh, n.child_or_first, lp, o, inv_d, out);
        reference_node(bvh, n.child_or_first + 1, lp, o, inv_d, out);
        return;
    }
    for (unsigned k = 0; k < n.count; ++k) {
        const MfTriangle& tr = bvh.triangles[n.child_or_first + k];
        float t, bary[2];
        int front;
        if (mf_intersect_triangle(&lp, tr.v0, tr.v1, tr.v2, &t, &front, bary))
            out.push_back(MfHit{t, mf_grid_patch(tr.patch, bvh.cells.data(), bary) | (front ? MF_FRONT_BIT : 0u)});
    }
}

}  // namespace

Bvh build_bvh(const std::vector<MfTriangle>& tris, unsigned max_leaf, unsigned threads) {
    Bvh bvh;
    if (tris.empty()) return bvh;
    Builder b{tris, {}, {}, {}, max_leaf};
    b.boxes.resize(tris.size());
    b.centroid.resize(3 * tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i) {
        b.boxes[i].grow(tris[i].v0);
        b.boxes[i].grow(tris[i].v1);
        b.boxes[i].grow(tris[i].v2);
        for (int a = 0; a < 3; ++a)
            b.centroid[3 * i + static_cast<std::size_t>(a)] =
                (tris[i].v0[a] + tris[i].v1[a] + tris[i].v2[a]) / 3.0f;
    }
    b.order.resize(tris.size());
    std::iota(b.order.begin(), b.order.end(), 0u);
    bvh.nodes.reserve(2 * tris.size());
    bvh.nodes.push_back(MfBvhNode{});
    // subtrees on up to twice the threads (their sizes differ): the same hierarchy for any number
    const unsigned cores = threads > 0 ? threads : unsigned(usable_cpus());
    int spawn = 0;
    while (cores > 1 && (1u << spawn) < 2 * cores && spawn < 5) ++spawn;
    b.split(bvh.nodes, 0, 0, static_cast<unsigned>(tris.size()), 0, spawn);
    bvh.triangles.resize(tris.size());
    for (std::size_t k = 0; k < tris.size(); ++k) bvh.triangles[k] = tris[b.order[k]];
    return bvh;
}

std::vector<MfWideNode> widen_bvh(const Bvh& bvh) {
    std::vector<MfWideNode> out;
    if (bvh.nodes.empty()) return out;
    auto area = [&](std::uint32_t n) {
        const MfBvhNode& b = bvh.nodes[n];
        const float dx = b.bmax[0] - b.bmin[0], dy = b.bmax[1] - b.bmin[1], dz = b.bmax[2] - b.bmin[2];
        return dx * dy + dy * dz + dz * dx;
    };
    // makes the wide node of binary node r; returns its index
    std::function<std::uint32_t(std::uint32_t)> make = [&](std::uint32_t r) -> std::uint32_t {
        const auto me = static_cast<std::uint32_t>(out.size());
        out.emplace_back();
        std::vector<std::uint32_t> kids;
        const MfBvhNode& rn = bvh.nodes[r];
        if (rn.count > 0) kids = {r};
        else kids = {rn.child_or_first, rn.child_or_first + 1};
        while (kids.size() < MF_WIDTH) {
            int best = -1;
            float best_area = -1.0f;
            for (std::size_t i = 0; i < kids.size(); ++i)
                if (bvh.nodes[kids[i]].count == 0 && area(kids[i]) > best_area) {
                    best_area = area(kids[i]);
                    best = static_cast<int>(i);
                }
            if (best < 0) break;
            const std::uint32_t c = bvh.nodes[kids[std::size_t(best)]].child_or_first;
            kids[std::size_t(best)] = c;
            kids.push_back(c + 1);
        }
        MfWideNode w{};
        for (int k = 0; k < MF_WIDTH; ++k) {
            w.child[k] = MF_NO_CHILD;
            w.count[k] = 0;
            w.lo_x[k] = w.lo_y[k] = w.lo_z[k] = w.hi_x[k] = w.hi_y[k] = w.hi_z[k] = MF_FAR_BOX;
        }
        for (std::size_t k = 0; k < kids.size(); ++k) {
            const MfBvhNode& b = bvh.nodes[kids[k]];
            w.lo_x[k] = b.bmin[0];
            w.lo_y[k] = b.bmin[1];
            w.lo_z[k] = b.bmin[2];
            w.hi_x[k] = b.bmax[0];
            w.hi_y[k] = b.bmax[1];
            w.hi_z[k] = b.bmax[2];
            if (b.count > 0) {
                w.child[k] = b.child_or_first;
                w.count[k] = b.count;
            } else {
                w.child[k] = make(kids[k]);  // (out grows: w is a local copy)
            }
        }
        out[me] = w;
        return me;
    };
    make(0);
    return out;
}

void triangles_may_meet(const std::vector<MfWideNode>& nodes, const std::vector<MfTriangle>& tris,
                        const BoxSlab& r, std::vector<std::uint32_t>& out) {
    if (nodes.empty()) return;
    // in double, and each triangle's tests widened by a few ulps of its distance from ref: the
    // segment test's rounding grows with the triangle's coordinates, not the region's
    auto off = [&](const float* p, int a) { return double(p[a]) - double(r.ref[a]); };
    auto along = [&](const float* p) {
        return off(p, 0) * double(r.v[0]) + off(p, 1) * double(r.v[1]) + off(p, 2) * double(r.v[2]);
    };
    auto reach = [&](const float* p) {
        return std::max({std::fabs(off(p, 0)), std::fabs(off(p, 1)), std::fabs(off(p, 2))});
    };
    auto meets = [&](const float* lo, const float* hi) {
        return lo[0] <= r.bmax[0] && hi[0] >= r.bmin[0] && lo[1] <= r.bmax[1] && hi[1] >= r.bmin[1] &&
               lo[2] <= r.bmax[2] && hi[2] >= r.bmin[2];
    };
    unsigned stack[MF_BVH_STACK * MF_WIDTH];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const MfWideNode& n = nodes[stack[--sp]];
        bool in[MF_WIDTH];  // the children whose boxes meet the region's (empty ones lie far away)
        for (int k = 0; k < MF_WIDTH; ++k)
            in[k] = (n.lo_x[k] <= r.bmax[0]) & (n.hi_x[k] >= r.bmin[0]) & (n.lo_y[k] <= r.bmax[1]) &
                    (n.hi_y[k] >= r.bmin[1]) & (n.lo_z[k] <= r.bmax[2]) & (n.hi_z[k] >= r.bmin[2]);
        for (int k = 0; k < MF_WIDTH; ++k) {
            if (!in[k] || n.child[k] == MF_NO_CHILD) continue;
            if (n.count[k] == 0) {
                stack[sp++] = n.child[k];
                continue;
            }
            for (unsigned j = 0; j < n.count[k]; ++j) {
                const MfTriangle& tr = tris[n.child[k] + j];
                const double pad = 1e-6 * std::max({reach(tr.v0), reach(tr.v1), reach(tr.v2)});
                float lo[3], hi[3];
                for (int a = 0; a < 3; ++a) {
                    lo[a] = float(double(std::min({tr.v0[a], tr.v1[a], tr.v2[a]})) - pad);
                    hi[a] = float(double(std::max({tr.v0[a], tr.v1[a], tr.v2[a]})) + pad);
                }
                if (!meets(lo, hi)) continue;
                const double a0 = along(tr.v0), a1 = along(tr.v1), a2 = along(tr.v2);
                if (std::max({a0, a1, a2}) >= double(r.lo) - pad && std::min({a0, a1, a2}) <= double(r.hi) + pad)
                    out.push_back(n.child[k] + j);
            }
        }
    }
}

void reference_all_hits(const Bvh& bvh, const float o[3], const float d[3],
                        std::vector<MfHit>& out) {
    if (bvh.nodes.empty()) return;
    MfLinePrep lp = mf_prepare_line(o, d);
    float inv_d[3] = {1.0f / d[0], 1.0f / d[1], 1.0f / d[2]};
    reference_node(bvh, 0, lp, o, inv_d, out);
}

}  // namespace mflm
