// line_batch.cpp — drives intersect_static.cl and intersect_dynamic.cl (lines through the
// sphere, and first-shot rays) or intersect_bundles.cl (parallel bundles) over a batch of lines
// and turns their output into sorted per-line hit lists; lines with more hits than the kernels'
// caps are redone exactly by the C++ reference, and bundle buffers that fill up are grown and
// the launch repeated, so no hit is ever dropped.
#include "engine/line_batch.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <cstring>

#include "cl/kernel_args.h"
#include "util/clock.h"
#include "util/error.h"

namespace mflm {
namespace {

constexpr std::uint32_t kStaticCap = 32;
// bundles: room a work-item's region first gets per grid cell of its rows (a typical scene has
// about one hit per cell, most cells' lines missing the box); a region that overflows grows to
// what it needed and the launch is repeated
constexpr std::size_t kBundleHitsPerCell = 2;
// intersect_bundles_static: a work-item traverses the hierarchy once for a packet of up to 64
// bundles (MF_PACKET; more bundles share each node fetch) over one strip of their rows; a bundle
// of side M has min(8, M / 32) strips, and a launch aims at eight work-items (two cores: fewer
// leave one idle behind a heavy packet, more repeat the traversal)
constexpr std::uint32_t kBundleStrips = 8;
constexpr std::size_t kMaxBundlesPerItem = 64;
constexpr std::size_t kBundleItems = 8;

std::uint32_t bundle_strips(std::uint32_t side) {
    return std::max<std::uint32_t>(1, std::min(kBundleStrips, side / 32));
}
constexpr std::uint32_t kDynamicCap = 8;
static_assert(kDynamicCap <= MF_DYN_PENDING, "intersect_dynamic gathers a frame's hits whole");
constexpr std::size_t kDynamicSlots = std::size_t(1) << 19;  // (task, frame) pairs per launch

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

// Hits appended by kernels, by slot (a counting sort, MF_OVERFLOW_SLOT masked off): `runs` runs
// of them, run r at h + r * stride holding counts[r]; out[start[s] .. start[s + 1]) are slot s's,
// in the order they were appended. With 0 < split < runs, runs [0, split) and [split, runs) hold
// disjoint slots and are counted and placed on two threads. `at` is scratch (kept by the caller,
// so a batch does not allocate it anew).
template <class Out, class Convert>
void bucket_by_slot(const MfFrameHit* h, std::size_t stride, const std::uint32_t* counts,
                    std::size_t runs, std::size_t slots, std::vector<std::uint32_t>& start,
                    std::vector<Out>& out, Convert convert, std::vector<std::uint32_t>& at,
                    std::size_t split = 0) {
    start.assign(slots + 1, 0);
    auto count = [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r)
            for (std::size_t x = 0; x < counts[r]; ++x) ++start[(h[r * stride + x].slot & ~MF_OVERFLOW_SLOT) + 1];
    };
    auto place = [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r)
            for (std::size_t x = 0; x < counts[r]; ++x) {
                const MfFrameHit& e = h[r * stride + x];
                out[at[e.slot & ~MF_OVERFLOW_SLOT]++] = convert(e);
            }
    };
    const bool two = split > 0 && split < runs;
    auto both = [&](auto pass) {
        if (!two) return pass(0, runs);
        std::thread helper([&] { pass(split, runs); });
        pass(0, split);
        helper.join();
    };
    both(count);
    for (std::size_t k = 0; k < slots; ++k) start[k + 1] += start[k];
    out.resize(start[slots]);
    at.assign(start.begin(), start.end() - 1);
    both(place);
}

// A hit as one integer that orders like hit_before: t (in [0, 1], so its bits order as the
// number once -0 is +0), then front before back, then the patch.
inline std::uint64_t hit_key(const MfHit& h) {
    const float t = h.t + 0.0f;
    std::uint32_t bits;
    std::memcpy(&bits, &t, sizeof bits);
    const std::uint32_t side = (h.patch_side & MF_FRONT_BIT) ? 0u : MF_FRONT_BIT;
    return (std::uint64_t(bits) << 32) | side | (h.patch_side & MF_PATCH_MASK);
}
inline MfHit hit_of_key(std::uint64_t k) {
    MfHit h;
    const auto bits = static_cast<std::uint32_t>(k >> 32);
    std::memcpy(&h.t, &bits, sizeof bits);
    const auto low = static_cast<std::uint32_t>(k);
    h.patch_side = (low & MF_PATCH_MASK) | ((low & MF_FRONT_BIT) ? 0u : MF_FRONT_BIT);
    return h;
}

// Sorts one line's hits along it (hit_before): the few a line has on integer keys, without
// branches on the data up to four (a sorting network), std::sort past 16.
void sort_along_line(MfHit* b, MfHit* e) {
    const std::ptrdiff_t n = e - b;
    if (n < 2) return;
    if (n > 16) {
        std::sort(b, e, [](const MfHit& x, const MfHit& y) { return hit_before(x, y); });
        return;
    }
    std::uint64_t k[16];
    for (std::ptrdiff_t i = 0; i < n; ++i) k[i] = hit_key(b[i]);
    auto swap_if = [&](int i, int j) {
        const std::uint64_t lo = std::min(k[i], k[j]), hi = std::max(k[i], k[j]);
        k[i] = lo;
        k[j] = hi;
    };
    if (n == 2) {
        swap_if(0, 1);
    } else if (n == 3) {
        swap_if(0, 1);
        swap_if(1, 2);
        swap_if(0, 1);
    } else if (n == 4) {
        swap_if(0, 1);
        swap_if(2, 3);
        swap_if(0, 2);
        swap_if(1, 3);
        swap_if(1, 2);
    } else {
        for (std::ptrdiff_t i = 1; i < n; ++i) {
            const std::uint64_t v = k[i];
            std::ptrdiff_t j = i;
            for (; j > 0 && v < k[j - 1]; --j) k[j] = k[j - 1];
            k[j] = v;
        }
    }
    for (std::ptrdiff_t i = 0; i < n; ++i) b[i] = hit_of_key(k[i]);
}

bool frame_hit_before(const FrameHit& a, const FrameHit& b) {
    if (a.frame != b.frame) return a.frame < b.frame;
    return hit_before(a.hit, b.hit);
}

}  // namespace

std::uint32_t bundle_side_for(double radius, double patch_size) {
    const double side = patch_size > 0.0 ? std::floor(2.0 * radius / patch_size) : 2.0;
    return static_cast<std::uint32_t>(std::clamp(side, 2.0, 4096.0));
}

std::uint32_t bundles_per_batch(std::uint32_t bundle_side) {
    const std::size_t packets = std::max<std::size_t>(1, kBundleItems / bundle_strips(bundle_side));
    return static_cast<std::uint32_t>(packets * kMaxBundlesPerItem);
}

double bundle_line_share(const PatchScene& ps) {
    const double r = ps.radius;
    return ps.box_area() / (16.0 * r * r);
}

MfLineParams line_params(const PatchScene& ps, std::uint64_t seed, std::uint32_t bundle_side) {
    MfLineParams p{};
    for (int a = 0; a < 3; ++a) {
        p.centre[a] = ps.centre[a];
        p.box_min[a] = ps.box_min[a];
        p.box_max[a] = ps.box_max[a];
    }
    p.radius = ps.radius;
    p.seed_lo = static_cast<mf_u32>(seed & 0xffffffffu);
    p.seed_hi = static_cast<mf_u32>(seed >> 32);
    p.bundle_side = bundle_side;
    return p;
}

struct LineBatcher::Impl {
    ClContext& cl;
    const PatchScene& ps;
    MfLineParams prm;
    int frame_offset, n_frames;
    std::uint32_t n_words;
    BoundKernel k_static, k_dynamic, k_bundle_static, k_bundle_dynamic;
    DeviceBuffer<MfLineParams> d_prm;
    DeviceBuffer<MfWideNode> d_static_nodes, d_group_nodes;
    std::size_t n_static_nodes = 0;
    DeviceBuffer<MfTriangle> d_static_tris, d_group_tris;
    DeviceBuffer<MfMotionGroup> d_groups;
    DeviceBuffer<MfAffine> d_forward, d_inverse;
    DeviceBuffer<MfBundle> d_bundles;
    // bundles: each work-item's static hits in its own region, and how many it found
    DeviceBuffer<MfFrameHit> d_region_hits;
    DeviceBuffer<std::uint32_t> d_item_counts;
    std::size_t region_cap = 0;
    std::vector<std::uint32_t> item_counts;
    // the dynamic kernels' appended hits (intersect_bundles_dynamic, intersect_dynamic) behind
    // their counter
    DeviceBuffer<MfFrameHit> d_frame_hits;
    DeviceBuffer<std::uint32_t> d_n_frame_hits;
    float margin = 0.0f;  // bundles: world distance by which candidate cells are widened
    DeviceBuffer<float> d_frame_boxes;
    DeviceBuffer<MfHit> d_hits, d_dyn_scratch;
    DeviceBuffer<std::uint32_t> d_counts, d_masks;
    DeviceBuffer<MfDynamicTask> d_tasks;
    DeviceBuffer<MfLine> d_given;
    const std::vector<MfLine>* given = nullptr;  // set while run_given works
    std::vector<MfMotionGroup> groups;
    // host scratch
    std::vector<std::uint32_t> counts, masks;
    std::vector<MfHit> scratch;
    std::vector<MfDynamicTask> tasks;
    std::vector<MfBundle> bundles;
    std::vector<MfFrameHit> frame_hits;
    std::vector<std::uint32_t> slot_start, bucket_at;

    Impl(ClContext& c, const PatchScene& p, std::uint64_t seed, int fo, int nf, std::uint32_t side)
        : cl(c), ps(p), prm(line_params(p, seed, side)), frame_offset(fo), n_frames(nf),
          n_words(static_cast<std::uint32_t>((p.groups.size() + 31) / 32)),
          d_prm(c, 1, CL_MEM_READ_ONLY), d_static_nodes(c, 1, CL_MEM_READ_ONLY),
          d_group_nodes(c, 1, CL_MEM_READ_ONLY), d_static_tris(c, 1, CL_MEM_READ_ONLY),
          d_group_tris(c, 1, CL_MEM_READ_ONLY), d_groups(c, 1, CL_MEM_READ_ONLY),
          d_forward(c, 1, CL_MEM_READ_ONLY), d_inverse(c, 1, CL_MEM_READ_ONLY),
          d_bundles(c, 1, CL_MEM_READ_ONLY), d_region_hits(c, 1), d_item_counts(c, 1),
          d_frame_hits(c, 1), d_n_frame_hits(c, 1),
          d_frame_boxes(c, 1, CL_MEM_READ_ONLY),
          d_hits(c, 1), d_dyn_scratch(c, 1), d_counts(c, 1), d_masks(c, 1),
          d_tasks(c, 1, CL_MEM_READ_ONLY), d_given(c, 1, CL_MEM_READ_ONLY) {
        MFLM_CHECK(fo >= 0 && nf >= 1 && fo + nf <= ps.frames.count(),
                   "frames " << fo << "+" << nf << " of " << ps.frames.count());
        k_static = BoundKernel(cl.program("intersect_static"), "intersect_static",
                   {"prm", "first_line", "n", "nodes", "n_nodes", "tris", "cap", "hits", "counts", "groups", "n_groups", "group_masks", "given", "use_given"});
        k_dynamic = BoundKernel(cl.program("intersect_dynamic"), "intersect_dynamic",
                   {"prm", "first_line", "tasks", "n_tasks", "n_frames", "frame_offset", "groups", "inverse", "frame_boxes", "nodes", "tris", "cap", "scratch", "capacity", "out", "n_out", "given", "use_given"});
        if (side > 0) {
            MFLM_CHECK(side <= 4096, "bundles of " << side << " x " << side << " lines");
            k_bundle_static = BoundKernel(cl.program("intersect_bundles"), "intersect_bundles_static",
                   {"prm", "first", "n", "bundles", "n_bundles", "bundles_per_item", "rows_per_item", "nodes", "tris", "margin", "region_cap", "out", "n_out"});
            k_bundle_dynamic = BoundKernel(cl.program("intersect_bundles"), "intersect_bundles_dynamic",
                   {"prm", "first", "n", "bundles", "n_bundles", "bundles_per_item", "nodes", "node_base", "tris", "tri_base", "forward", "inverse", "frame_base", "n_frames", "margin", "capacity", "out", "n_out"});
            // rounding moves a line or a projected vertex by a few ulps of the coordinates; the
            // exact test then decides, so the margin only has to exceed that
            float extent = ps.radius;
            for (int a = 0; a < 3; ++a) extent = std::max(extent, ps.radius + std::fabs(ps.centre[a]));
            margin = 1e-5f * extent;
        }
        d_prm.upload(&prm, 1);
        {
            const std::vector<MfWideNode> wide = widen_bvh(ps.static_bvh);
            n_static_nodes = wide.size();
            d_static_nodes.upload(wide);
        }
        d_static_tris.upload(ps.static_bvh.triangles);
        std::vector<MfWideNode> gnodes;
        std::vector<MfTriangle> gtris;
        std::vector<MfAffine> fwd, inv;
        std::vector<float> boxes;
        for (const auto& g : ps.groups) {
            MfMotionGroup mg{};
            mg.node_base = static_cast<mf_u32>(gnodes.size());
            mg.tri_base = static_cast<mf_u32>(gtris.size());
            mg.frame_base = static_cast<mf_u32>(inv.size());
            for (int a = 0; a < 3; ++a) {
                mg.vol_min[a] = g.volume_min[a];
                mg.vol_max[a] = g.volume_max[a];
            }
            const std::vector<MfWideNode> wide = widen_bvh(g.bvh);
            gnodes.insert(gnodes.end(), wide.begin(), wide.end());
            gtris.insert(gtris.end(), g.bvh.triangles.begin(), g.bvh.triangles.end());
            fwd.insert(fwd.end(), g.forward.begin(), g.forward.end());
            inv.insert(inv.end(), g.inverse.begin(), g.inverse.end());
            boxes.insert(boxes.end(), g.frame_boxes.begin(), g.frame_boxes.end());
            groups.push_back(mg);
        }
        d_groups.upload(groups);
        d_group_nodes.upload(gnodes);
        d_group_tris.upload(gtris);
        d_forward.upload(fwd);
        d_inverse.upload(inv);
        d_frame_boxes.upload(boxes);
    }

    // Runs `launch(capacity)` (the kernels appending to d_frame_hits, at most `capacity` written)
    // until everything fits: a full buffer is grown and the launches repeated. Returns how many
    // hits were appended.
    template <class Launch>
    std::uint32_t append_frame_hits(Launch launch, BatchHits& out) {
        std::uint32_t found = 0;
        for (std::size_t capacity = std::max<std::size_t>(d_frame_hits.capacity(), 4096);;) {
            d_frame_hits.reserve(capacity);
            d_n_frame_hits.zero(1);
            launch(static_cast<cl_uint>(d_frame_hits.capacity()));
            d_n_frame_hits.download(&found, 1);
            if (found <= d_frame_hits.capacity()) return found;
            capacity = std::size_t(found) + found / 4;
            ++out.relaunches;
        }
    }

    MfLine line_of(std::uint64_t first, std::uint32_t i) const {
        return given ? (*given)[i] : mf_line(&prm, first + i);
    }

    // Lines with more hits than the kernel kept: every hit again from the C++ reference.
    void redo_static(std::uint64_t first, std::uint32_t i, std::uint32_t count, BatchHits& out) {
        MfLine line = line_of(first, i);
        scratch.clear();
        reference_all_hits(ps.static_bvh, line.o, line.d, scratch);
        MFLM_CHECK(scratch.size() == count, "line " << first + i << ": kernel counted " << count
                                                    << " static hits, reference found "
                                                    << scratch.size());
        out.static_hits.insert(out.static_hits.end(), scratch.begin(), scratch.end());
        ++out.overflow_lines;
    }

    // The sorted static lists of lines first .. first + n - 1 from the kernel's hits (h: `cap`
    // per line, counts[] the true numbers); overflowing lines are redone by the reference.
    // Returns the seconds the redoing took.
    double assemble_static(std::uint64_t first, std::uint32_t n, const MfHit* h, std::uint32_t cap,
                           BatchHits& out) {
        double redo = 0.0;
        out.static_offsets.assign(n + 1, 0);
        out.static_hits.clear();
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::size_t begin = out.static_hits.size();
            if (counts[i] <= cap) {
                out.static_hits.insert(out.static_hits.end(), h + std::size_t(i) * cap,
                                       h + std::size_t(i) * cap + counts[i]);
            } else {
                auto r0 = std::chrono::steady_clock::now();
                redo_static(first, i, counts[i], out);
                redo += seconds_since(r0);
            }
            std::sort(out.static_hits.begin() + static_cast<std::ptrdiff_t>(begin), out.static_hits.end(),
                      [](const MfHit& a, const MfHit& b) { return hit_before(a, b); });
            out.static_offsets[i + 1] = static_cast<std::uint32_t>(out.static_hits.size());
        }
        return redo;
    }

    // The arguments both bundle kernels begin with: the line space, the batch's slots, its
    // bundles and how many a work-item takes.
    void set_bundle_args(BoundKernel& k, std::uint64_t first, std::uint32_t n, std::size_t per_item) {
        k.set("prm", d_prm.get());
        k.set("first", static_cast<cl_ulong>(first));
        k.set("n", n);
        k.set("bundles", d_bundles.get());
        k.set("n_bundles", static_cast<cl_uint>(bundles.size()));
        k.set("bundles_per_item", static_cast<cl_uint>(per_item));
    }

    // Bundle lines: packets of bundles traverse each hierarchy, the triangles reached are
    // rasterized onto their grids (intersect_bundles.cl).
    void run_bundles(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
        auto t0 = std::chrono::steady_clock::now();
        out.first_line = first;
        out.n = n;
        out.overflow_lines = 0;
        out.relaunches = 0;
        const std::uint64_t cells = std::uint64_t(prm.bundle_side) * prm.bundle_side;
        bundles.clear();
        for (std::uint64_t b = first / cells; b <= (first + n - 1) / cells; ++b)
            bundles.push_back(mf_bundle(&prm, b));
        d_bundles.upload(bundles);
        out.static_offsets.assign(n + 1, 0);
        out.static_hits.clear();
        const auto n_tris = static_cast<cl_uint>(ps.static_bvh.triangles.size());
        if (n_tris > 0) {
            // work-items: packets of up to 64 bundles, large bundles split into strips of rows,
            // about kBundleItems a launch
            const std::uint32_t strips = bundle_strips(prm.bundle_side);
            const std::uint32_t rows = (prm.bundle_side + strips - 1) / strips;
            const std::size_t per_item = std::min<std::size_t>(
                kMaxBundlesPerItem, std::max<std::size_t>(1, bundles.size() * strips / kBundleItems));
            const std::size_t items_x = (prm.bundle_side + rows - 1) / rows;
            const std::size_t items_y = (bundles.size() + per_item - 1) / per_item;
            const std::size_t items = items_x * items_y;
            // each work-item's region: room for kBundleHitsPerCell hits a cell of its rows to
            // begin with, then what the busiest region of an earlier launch needed
            if (region_cap == 0)
                region_cap = std::max<std::size_t>(
                    1024, std::size_t(rows) * prm.bundle_side * per_item * kBundleHitsPerCell);
            item_counts.resize(items);
            for (;;) {
                d_region_hits.reserve(items * region_cap);
                d_item_counts.reserve(items);
                BoundKernel& k = k_bundle_static;
                set_bundle_args(k, first, n, per_item);
                k.set("rows_per_item", rows);
                k.set("nodes", d_static_nodes.get());
                k.set("tris", d_static_tris.get());
                k.set("margin", margin);
                k.set("region_cap", static_cast<cl_uint>(region_cap));
                k.set("out", d_region_hits.get());
                k.set("n_out", d_item_counts.get());
                cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(items_x, items_y),
                                                cl::NDRange(1, 1));
                d_item_counts.download(item_counts.data(), items);
                const std::size_t most = *std::max_element(item_counts.begin(), item_counts.end());
                if (most <= region_cap) break;
                region_cap = most + most / 4;
                ++out.relaunches;
            }
            times.intersect += seconds_since(t0);

            // the lists: hits counted by line, placed, then sorted along each line -- on two
            // threads, each taking half the packets, whose lines are the batch's first and
            // second part (slots below and from `split`)
            auto t1 = std::chrono::steady_clock::now();
            const std::size_t half_packets = items_y / 2, half = half_packets * items_x;
            const std::uint64_t split_line =
                (first / cells + half_packets * per_item) * cells;
            const std::uint32_t split = static_cast<std::uint32_t>(
                std::min<std::uint64_t>(n, split_line > first ? split_line - first : 0));
            d_region_hits.read_mapped(items * region_cap, [&](const MfFrameHit* h) {
                bucket_by_slot(h, region_cap, item_counts.data(), items, n, out.static_offsets,
                               out.static_hits, [](const MfFrameHit& x) { return x.hit; },
                               bucket_at, half);
            });
            auto sort = [&](std::uint32_t s0, std::uint32_t s1) {
                for (std::uint32_t i = s0; i < s1; ++i)
                    sort_along_line(out.static_hits.data() + out.static_offsets[i],
                                    out.static_hits.data() + out.static_offsets[i + 1]);
            };
            std::thread helper([&] { sort(split, n); });
            sort(0, split);
            helper.join();
            times.merge += seconds_since(t1);
        } else {
            times.intersect += seconds_since(t0);
        }

        // dynamic hits: every motion group's triangles at every frame, appended with their
        // slot and frame; a full buffer is grown and the launches repeated
        out.dynamic_offsets.assign(n + 1, 0);
        out.dynamic_hits.clear();
        if (groups.empty()) return;
        auto t2 = std::chrono::steady_clock::now();
        const std::uint32_t found = append_frame_hits([&](cl_uint capacity) {
            for (std::size_t gi = 0; gi < groups.size(); ++gi) {
                const auto n_group_tris = static_cast<cl_uint>(ps.groups[gi].bvh.triangles.size());
                if (n_group_tris == 0) continue;
                // work-items: packets of up to 64 bundles, one a frame
                const std::size_t per_item = std::min<std::size_t>(kMaxBundlesPerItem, bundles.size());
                BoundKernel& k = k_bundle_dynamic;
                set_bundle_args(k, first, n, per_item);
                k.set("nodes", d_group_nodes.get());
                k.set("node_base", static_cast<cl_uint>(groups[gi].node_base));
                k.set("tris", d_group_tris.get());
                k.set("tri_base", static_cast<cl_uint>(groups[gi].tri_base));
                k.set("forward", d_forward.get());
                k.set("inverse", d_inverse.get());
                k.set("frame_base", static_cast<cl_uint>(groups[gi].frame_base + std::uint32_t(frame_offset)));
                k.set("n_frames", static_cast<cl_uint>(n_frames));
                k.set("margin", margin);
                k.set("capacity", capacity);
                k.set("out", d_frame_hits.get());
                k.set("n_out", d_n_frame_hits.get());
                cl.queue().enqueueNDRangeKernel(
                    k.kernel(), cl::NullRange,
                    cl::NDRange((bundles.size() + per_item - 1) / per_item, std::size_t(n_frames)),
                    cl::NDRange(1, 1));
            }
        }, out);
        times.intersect += seconds_since(t2);

        // by line (read where the kernel wrote them), then by frame and along the line
        auto t3 = std::chrono::steady_clock::now();
        d_frame_hits.read_mapped(found, [&](const MfFrameHit* h) {
            bucket_by_slot(h, found, &found, 1, n, out.dynamic_offsets, out.dynamic_hits,
                           [](const MfFrameHit& x) { return FrameHit{x.frame, x.hit}; }, bucket_at);
        });
        for (std::uint32_t i = 0; i < n; ++i)
            std::sort(out.dynamic_hits.begin() + out.dynamic_offsets[i],
                      out.dynamic_hits.begin() + out.dynamic_offsets[i + 1],
                      [](const FrameHit& a, const FrameHit& b) { return frame_hit_before(a, b); });
        times.merge += seconds_since(t3);
    }

    void run(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
        if (!given && prm.bundle_side > 0) return run_bundles(first, n, out, times);
        auto t0 = std::chrono::steady_clock::now();
        const cl_uint use_given = given ? 1u : 0u;
        if (given) d_given.upload(*given);
        out.first_line = first;
        out.n = n;
        out.overflow_lines = 0;
        out.relaunches = 0;
        d_hits.reserve(std::size_t(n) * kStaticCap);
        d_counts.reserve(n);
        d_masks.reserve(std::size_t(n) * std::max(n_words, 1u));
        k_static.set("prm", d_prm.get());
        k_static.set("first_line", static_cast<cl_ulong>(first));
        k_static.set("n", n);
        k_static.set("nodes", d_static_nodes.get());
        k_static.set("n_nodes", static_cast<cl_uint>(n_static_nodes));
        k_static.set("tris", d_static_tris.get());
        k_static.set("cap", kStaticCap);
        k_static.set("hits", d_hits.get());
        k_static.set("counts", d_counts.get());
        k_static.set("groups", d_groups.get());
        k_static.set("n_groups", static_cast<cl_uint>(groups.size()));
        k_static.set("group_masks", d_masks.get());
        k_static.set("given", d_given.get());
        k_static.set("use_given", use_given);
        // fixed work-group sizes: PoCL generates code per local size, so one size means one build
        cl.queue().enqueueNDRangeKernel(k_static.kernel(), cl::NullRange, cl::NDRange(round_up(n, 64)),
                                        cl::NDRange(64));
        counts.resize(n);
        masks.resize(std::size_t(n) * n_words);
        d_counts.download(counts.data(), n);
        d_masks.download(masks.data(), masks.size());
        times.intersect += seconds_since(t0);

        // static lists, sorted; overflowing lines redone by the reference
        auto t1 = std::chrono::steady_clock::now();
        // the hits read where the kernel wrote them: only each line's own (no copy on a CPU)
        double redo = 0.0;
        d_hits.read_mapped(std::size_t(n) * kStaticCap,
                           [&](const MfHit* h) { redo = assemble_static(first, n, h, kStaticCap, out); });
        tasks.clear();
        for (std::uint32_t i = 0; i < n; ++i)
            for (std::uint32_t w = 0; w < n_words; ++w)
                for (std::uint32_t b = 0, m = masks[std::size_t(i) * n_words + w]; m; ++b, m >>= 1)
                    if (m & 1u) tasks.push_back(MfDynamicTask{i, 32 * w + b});
        double merge = seconds_since(t1) - redo;
        times.intersect += redo;

        // dynamic hits, labelled with their frame
        out.dynamic_offsets.assign(n + 1, 0);
        out.dynamic_hits.clear();
        if (tasks.empty()) {
            times.merge += merge;
            return;
        }
        const std::size_t per_launch = std::max<std::size_t>(1, kDynamicSlots / std::size_t(n_frames));
        std::uint32_t next_line = 0;  // first line whose start offset is not yet set
        std::vector<FrameHit> line_hits;
        std::uint32_t current_line = tasks.front().line;
        auto close_line = [&](std::uint32_t line) {
            std::sort(line_hits.begin(), line_hits.end(), frame_hit_before);
            for (; next_line <= line; ++next_line)
                out.dynamic_offsets[next_line] = static_cast<std::uint32_t>(out.dynamic_hits.size());
            out.dynamic_hits.insert(out.dynamic_hits.end(), line_hits.begin(), line_hits.end());
            line_hits.clear();
        };
        for (std::size_t t_begin = 0; t_begin < tasks.size(); t_begin += per_launch) {
            auto t2 = std::chrono::steady_clock::now();
            const std::size_t nt = std::min(per_launch, tasks.size() - t_begin);
            d_tasks.upload(tasks.data() + t_begin, nt);
            d_dyn_scratch.reserve(nt * kDynamicCap);
            const std::uint32_t found = append_frame_hits([&](cl_uint capacity) {
                k_dynamic.set("prm", d_prm.get());
                k_dynamic.set("first_line", static_cast<cl_ulong>(first));
                k_dynamic.set("tasks", d_tasks.get());
                k_dynamic.set("n_tasks", static_cast<cl_uint>(nt));
                k_dynamic.set("n_frames", static_cast<cl_uint>(n_frames));
                k_dynamic.set("frame_offset", static_cast<cl_uint>(frame_offset));
                k_dynamic.set("groups", d_groups.get());
                k_dynamic.set("inverse", d_inverse.get());
                k_dynamic.set("frame_boxes", d_frame_boxes.get());
                k_dynamic.set("nodes", d_group_nodes.get());
                k_dynamic.set("tris", d_group_tris.get());
                k_dynamic.set("cap", kDynamicCap);
                k_dynamic.set("scratch", d_dyn_scratch.get());
                k_dynamic.set("capacity", capacity);
                k_dynamic.set("out", d_frame_hits.get());
                k_dynamic.set("n_out", d_n_frame_hits.get());
                k_dynamic.set("given", d_given.get());
                k_dynamic.set("use_given", use_given);
                cl.queue().enqueueNDRangeKernel(k_dynamic.kernel(), cl::NullRange,
                                                cl::NDRange(round_up(nt, 16)), cl::NDRange(16));
            }, out);
            times.intersect += seconds_since(t2);

            // by task (a counting sort: the tasks are in line order), then by line
            auto t3 = std::chrono::steady_clock::now();
            d_frame_hits.read_mapped(found, [&](const MfFrameHit* h) {
                bucket_by_slot(h, found, &found, 1, nt, slot_start, frame_hits,
                               [](const MfFrameHit& x) { return x; }, bucket_at);
            });
            for (std::size_t tk = 0; tk < nt; ++tk) {
                const MfDynamicTask& task = tasks[t_begin + tk];
                if (task.line != current_line) {
                    close_line(current_line);
                    current_line = task.line;
                }
                for (std::uint32_t x = slot_start[tk]; x < slot_start[tk + 1]; ++x) {
                    const MfFrameHit& fh = frame_hits[x];
                    if (!(fh.slot & MF_OVERFLOW_SLOT)) {
                        line_hits.push_back(FrameHit{fh.frame, fh.hit});
                        continue;
                    }
                    // more hits at this frame than the kernel keeps: the reference's
                    const MotionGroup& g = ps.groups[task.group];
                    const MfAffine& inv = g.inverse[std::size_t(frame_offset) + fh.frame];
                    MfLine line = line_of(first, task.line);
                    float o[3], d[3];
                    mf_apply_affine(&inv, line.o, 1.0f, o);
                    mf_apply_affine(&inv, line.d, 0.0f, d);
                    scratch.clear();
                    reference_all_hits(g.bvh, o, d, scratch);
                    MFLM_CHECK(scratch.size() == fh.hit.patch_side,
                               "line " << first + task.line << " frame " << fh.frame
                                       << ": kernel counted " << fh.hit.patch_side
                                       << " dynamic hits, reference " << scratch.size());
                    for (const auto& hh : scratch) line_hits.push_back(FrameHit{fh.frame, hh});
                    ++out.overflow_lines;
                }
            }
            merge += seconds_since(t3);
        }
        close_line(current_line);
        for (; next_line <= n; ++next_line)
            out.dynamic_offsets[next_line] = static_cast<std::uint32_t>(out.dynamic_hits.size());
        times.merge += merge;
    }
};

LineBatcher::LineBatcher(ClContext& cl, const PatchScene& ps, std::uint64_t seed,
                         int frame_offset, int n_frames, std::uint32_t bundle_side)
    : impl_(std::make_unique<Impl>(cl, ps, seed, frame_offset, n_frames, bundle_side)) {}
LineBatcher::~LineBatcher() = default;
void LineBatcher::run(std::uint64_t first_line, std::uint32_t n, BatchHits& out,
                      StageTimes& times) {
    impl_->given = nullptr;
    impl_->run(first_line, n, out, times);
}

void LineBatcher::run_given(const std::vector<MfLine>& lines, BatchHits& out, StageTimes& times) {
    MFLM_CHECK(lines.size() <= 0xffffffffu, lines.size() << " lines in one batch");
    impl_->given = &lines;
    try {
        impl_->run(0, static_cast<std::uint32_t>(lines.size()), out, times);
    } catch (...) {
        impl_->given = nullptr;
        throw;
    }
    impl_->given = nullptr;
}

}  // namespace mflm
