// bundle_lines.cpp — bundle lines through intersect_bundles.cl: packets of bundles traverse each
// hierarchy and the triangles reached are rasterized onto the bundles' grids; every work-item
// writes its static hits into a region of its own (grown and relaunched when one overflows),
// the dynamic kernel appends frame-labelled hits behind a counter.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <thread>

#include "engine/hit_sort.h"
#include "engine/line_batch_impl.h"
#include "engine/line_params.h"
#include "util/clock.h"

namespace mflm {
namespace {

// room a work-item's region first gets per grid cell of its rows (a typical scene has about one
// hit per cell, most cells' lines missing the box)
constexpr std::size_t kBundleHitsPerCell = 2;

// Whether a group's transforms at frame f are frame f - 1's, to the bit (forward and inverse: the
// kernel reads both).
bool same_pose(const MotionGroup& g, int f) {
    return std::memcmp(&g.forward[std::size_t(f)], &g.forward[std::size_t(f - 1)], sizeof(MfAffine)) == 0 &&
           std::memcmp(&g.inverse[std::size_t(f)], &g.inverse[std::size_t(f - 1)], sizeof(MfAffine)) == 0;
}

// A rigid group at rest: per frame f of the pass, how many frames after f take f's transform to
// the bit (0 for a frame that is not the first of such a run, or a group that never rests); such
// frames are not rasterized again, f's hits are copied to them. Empty: no group rests in the pass.
std::vector<std::vector<std::uint32_t>> frames_at_rest(const PatchScene& ps, int frame_offset, int n_frames) {
    std::vector<std::vector<std::uint32_t>> rest(ps.groups.size());
    bool any = false;
    for (std::size_t g = 0; g < ps.groups.size(); ++g) {
        const MotionGroup& mg = ps.groups[g];
        if (mg.only_frame >= 0 || mg.bvh.triangles.empty()) continue;
        std::vector<std::uint32_t>& r = rest[g];
        r.assign(std::size_t(n_frames), 0);
        int start = 0;
        for (int f = 1; f < n_frames; ++f) {
            if (same_pose(mg, frame_offset + f)) {
                ++r[std::size_t(start)];
                any = true;
            } else {
                start = f;
            }
        }
    }
    if (!any) rest.clear();
    return rest;
}

// Each line's dynamic hits of a run's first frame copied to the run's other frames (rest from
// frames_at_rest), then every line's hits by frame and along the line.
void copy_to_frames_at_rest(const PatchScene& ps, const std::vector<std::vector<std::uint32_t>>& rest,
                            std::uint32_t n, BatchHits& out) {
    std::vector<FrameHit> all;
    std::vector<std::uint32_t> offsets(std::size_t(n) + 1, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t k = out.dynamic_offsets[i]; k < out.dynamic_offsets[i + 1]; ++k) {
            const FrameHit& h = out.dynamic_hits[k];
            all.push_back(h);
            const std::int32_t g = ps.group[h.hit.patch_side & MF_PATCH_MASK];
            const std::uint32_t extra = g >= 0 && !rest[std::size_t(g)].empty() ? rest[std::size_t(g)][h.frame] : 0;
            for (std::uint32_t e = 1; e <= extra; ++e) all.push_back({h.frame + e, h.hit});
        }
        offsets[i + 1] = static_cast<std::uint32_t>(all.size());
    }
    out.dynamic_hits = std::move(all);
    out.dynamic_offsets = std::move(offsets);
}

}  // namespace

void LineBatcher::Impl::set_bundle_args(BoundKernel& k, std::uint64_t first, std::uint32_t n,
                                        std::size_t per_item) {
    k.set("prm", scene.prm.get());
    k.set("first", static_cast<cl_ulong>(first));
    k.set("n", n);
    k.set("bundles", d_bundles.get());
    k.set("n_bundles", static_cast<cl_uint>(bundles.size()));
    k.set("bundles_per_item", static_cast<cl_uint>(per_item));
}

void LineBatcher::Impl::run_bundles(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t cells = std::uint64_t(prm.bundle_side) * prm.bundle_side;
    bundles.clear();
    for (std::uint64_t b = first / cells; b <= (first + n - 1) / cells; ++b) bundles.push_back(mf_bundle(&prm, b));
    d_bundles.upload(bundles);
    out.static_offsets.assign(n + 1, 0);
    out.static_hits.clear();
    times.intersect += seconds_since(t0);
    if (!ps.static_bvh.triangles.empty()) bundle_static(first, n, out, times);
    out.dynamic_offsets.assign(n + 1, 0);
    out.dynamic_hits.clear();
    if (!scene.host_groups.empty()) bundle_dynamic(first, n, out, times);
}

// The static hits: work-items of packets of up to 64 bundles, large bundles split into strips
// of rows, about kBundleItems a launch; then the lists counted by line, placed and sorted along
// each line on two threads, each taking half the packets.
void LineBatcher::Impl::bundle_static(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t cells = std::uint64_t(prm.bundle_side) * prm.bundle_side;
    const std::uint32_t strips = bundle_strips(prm.bundle_side);
    const std::uint32_t rows = (prm.bundle_side + strips - 1) / strips;
    const std::size_t per_item = std::min<std::size_t>(
        kMaxBundlesPerItem, std::max<std::size_t>(1, bundles.size() * strips / kBundleItems));
    const std::size_t items_x = (prm.bundle_side + rows - 1) / rows;
    const std::size_t items_y = (bundles.size() + per_item - 1) / per_item;
    const std::size_t items = items_x * items_y;
    // each work-item's region: room for kBundleHitsPerCell hits a cell of its rows to begin
    // with, then what the busiest region of an earlier launch needed
    if (region_cap == 0)
        region_cap = std::max<std::size_t>(1024, std::size_t(rows) * prm.bundle_side * per_item * kBundleHitsPerCell);
    item_counts.resize(items);
    for (;;) {
        d_region_hits.reserve(items * region_cap);
        d_item_counts.reserve(items);
        BoundKernel& k = k_bundle_static;
        set_bundle_args(k, first, n, per_item);
        k.set("rows_per_item", rows);
        k.set("nodes", scene.static_nodes.get());
        k.set("tris", scene.static_tris.get());
        k.set("cells", scene.static_cells.get());
        k.set("margin", scene.margin);
        k.set("region_cap", static_cast<cl_uint>(region_cap));
        k.set("out", d_region_hits.get());
        k.set("n_out", d_item_counts.get());
        cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(items_x, items_y), cl::NDRange(1, 1));
        d_item_counts.download(item_counts.data(), items);
        const std::size_t most = *std::max_element(item_counts.begin(), item_counts.end());
        if (most <= region_cap) break;
        region_cap = most + most / 4;
        ++out.relaunches;
    }
    times.intersect += seconds_since(t0);

    // the two threads' lines are the batch's first and second part (slots below and from split)
    const auto t1 = std::chrono::steady_clock::now();
    const std::size_t half_packets = items_y / 2, half = half_packets * items_x;
    const std::uint64_t split_line = (first / cells + half_packets * per_item) * cells;
    const std::uint32_t split =
        static_cast<std::uint32_t>(std::min<std::uint64_t>(n, split_line > first ? split_line - first : 0));
    d_region_hits.read_mapped(items * region_cap, [&](const MfFrameHit* h) {
        bucket_by_slot(h, region_cap, item_counts.data(), items, n, out.static_offsets, out.static_hits,
                       [](const MfFrameHit& x) { return x.hit; }, bucket_at, half);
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
}

// The dynamic hits: every motion group's triangles at every frame (a one-frame group's at its own),
// appended with their slot and frame (a full buffer grown and the launches repeated); then by
// line, by frame and along it.
void LineBatcher::Impl::bundle_dynamic(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    const auto t2 = std::chrono::steady_clock::now();
    const std::vector<std::vector<std::uint32_t>> rest = frames_at_rest(ps, frame_offset, n_frames);
    const std::uint32_t found = append_frame_hits([&](cl_uint capacity) {
        for (std::size_t gi = 0; gi < scene.host_groups.size(); ++gi) {
            if (ps.groups[gi].bvh.triangles.empty()) continue;
            const MfMotionGroup& g = scene.host_groups[gi];
            // a deforming mesh's group of one frame: that frame alone (the frame labels are the
            // work-items' second index, so it starts there), when it is one of this pass's
            const int own = ps.groups[gi].only_frame - frame_offset;
            if (ps.groups[gi].only_frame >= 0 && (own < 0 || own >= n_frames)) continue;
            // work-items: packets of up to 64 bundles, one a frame
            const std::size_t per_item = std::min<std::size_t>(kMaxBundlesPerItem, bundles.size());
            BoundKernel& k = k_bundle_dynamic;
            set_bundle_args(k, first, n, per_item);
            k.set("nodes", scene.group_nodes.get());
            k.set("node_base", static_cast<cl_uint>(g.node_base));
            k.set("tris", scene.group_tris.get());
            k.set("cells", scene.group_cells.get());
            k.set("cell_base", static_cast<cl_uint>(g.cell_base));
            k.set("tri_base", static_cast<cl_uint>(g.tri_base));
            k.set("forward", scene.forward.get());
            k.set("inverse", scene.inverse.get());
            k.set("frame_base", static_cast<cl_uint>(g.frame_base + std::uint32_t(frame_offset)));
            k.set("n_frames", static_cast<cl_uint>(n_frames));
            k.set("margin", scene.margin);
            k.set("capacity", capacity);
            k.set("out", d_frame_hits.get());
            k.set("n_out", d_n_frame_hits.get());
            const std::size_t items = (bundles.size() + per_item - 1) / per_item;
            if (ps.groups[gi].only_frame >= 0) {
                cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NDRange(0, std::size_t(own)), cl::NDRange(items, 1),
                                                cl::NDRange(1, 1));
                continue;
            }
            // the frames that begin a run (all of them for a group never at rest), in launches of
            // consecutive frames
            const std::vector<std::uint32_t>* at_rest = rest.empty() ? nullptr : &rest[gi];
            auto starts = [&](int f) { return !at_rest || f == 0 || !same_pose(ps.groups[gi], frame_offset + f); };
            for (int a = 0; a < n_frames;) {
                if (!starts(a)) {
                    ++a;
                    continue;
                }
                int b = a + 1;
                while (b < n_frames && starts(b)) ++b;
                cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NDRange(0, std::size_t(a)),
                                                cl::NDRange(items, std::size_t(b - a)), cl::NDRange(1, 1));
                a = b;
            }
        }
    }, out);
    times.intersect += seconds_since(t2);

    const auto t3 = std::chrono::steady_clock::now();
    d_frame_hits.read_mapped(found, [&](const MfFrameHit* h) {
        bucket_by_slot(h, found, &found, 1, n, out.dynamic_offsets, out.dynamic_hits,
                       [](const MfFrameHit& x) { return FrameHit{x.frame, x.hit}; }, bucket_at);
    });
    if (!rest.empty()) copy_to_frames_at_rest(ps, rest, n, out);
    for (std::uint32_t i = 0; i < n; ++i)
        std::sort(out.dynamic_hits.begin() + out.dynamic_offsets[i], out.dynamic_hits.begin() + out.dynamic_offsets[i + 1],
                  frame_hit_before);
    times.merge += seconds_since(t3);
}

}  // namespace mflm
