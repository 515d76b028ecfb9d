// sphere_lines.cpp — lines through the sphere (and given rays, the first shot's) through
// intersect_static.cl, which also marks the motion volumes each line crosses, then
// intersect_dynamic.cl for those (line, group) tasks at every frame of the pass (a deforming mesh's
// group of one frame at that frame).
#include <algorithm>
#include <chrono>

#include "engine/hit_sort.h"
#include "engine/line_batch_impl.h"
#include "engine/patch_rays.h"
#include "util/clock.h"
#include "util/error.h"

namespace mflm {
namespace {

// each line's static hits kept by the kernel (more: the line is redone by the reference)
constexpr std::uint32_t kStaticCap = 32;
// each (task, frame)'s dynamic hits kept by the kernel (more: redone by the reference)
constexpr std::uint32_t kDynamicCap = 8;
static_assert(kDynamicCap <= MF_DYN_PENDING, "intersect_dynamic gathers a frame's hits whole");
constexpr std::size_t kDynamicSlots = std::size_t(1) << 19;  // (task, frame) pairs per launch

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

}  // namespace

void LineBatcher::Impl::launch_static(std::uint64_t first, std::uint32_t n) {
    d_hits.reserve(std::size_t(n) * kStaticCap);
    d_counts.reserve(n);
    d_masks.reserve(std::size_t(n) * std::max(n_words, 1u));
    k_static.set("prm", scene.prm.get());
    k_static.set("first_line", static_cast<cl_ulong>(first));
    k_static.set("n", n);
    k_static.set("nodes", scene.static_nodes.get());
    k_static.set("n_nodes", static_cast<cl_uint>(scene.n_static_nodes));
    k_static.set("tris", scene.static_tris.get());
    k_static.set("cells", scene.static_cells.get());
    k_static.set("cap", kStaticCap);
    k_static.set("hits", d_hits.get());
    k_static.set("counts", d_counts.get());
    k_static.set("groups", scene.groups.get());
    k_static.set("n_groups", static_cast<cl_uint>(scene.host_groups.size()));
    k_static.set("group_masks", d_masks.get());
    k_static.set("given", d_given.get());
    k_static.set("use_given", given ? 1u : 0u);
    k_static.set("given_from", d_given_from.get());
    // fixed work-group sizes: PoCL generates code per local size, so one size means one build
    cl.queue().enqueueNDRangeKernel(k_static.kernel(), cl::NullRange, cl::NDRange(round_up(n, 64)),
                                    cl::NDRange(64));
    counts.resize(n);
    masks.resize(std::size_t(n) * n_words);
    d_counts.download(counts.data(), n);
    d_masks.download(masks.data(), masks.size());
}

void LineBatcher::Impl::reach_of_given(std::uint32_t n, const BatchHits& out) {
    reach.assign(n, 1.0f);
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t k = out.static_offsets[i]; k < out.static_offsets[i + 1]; ++k)
            if (past(out.static_hits[k], (*given_from)[i])) {
                // the first place's cluster ends within kCoincidentT; one more for the rounding
                // of the box tests
                reach[i] = std::min(1.0f, out.static_hits[k].t + 2.0f * kCoincidentT);
                break;
            }
}

void LineBatcher::Impl::make_dynamic_tasks(std::uint32_t n) {
    tasks.clear();
    // a deforming mesh's group of a frame outside this pass has nothing to meet
    std::vector<std::uint32_t> in_pass(n_words, 0);
    for (std::size_t g = 0; g < ps.groups.size(); ++g) {
        const int own = ps.groups[g].only_frame;
        if (own < 0 || (own >= frame_offset && own < frame_offset + n_frames)) in_pass[g / 32] |= 1u << (g % 32);
    }
    for (std::uint32_t i = 0; i < n; ++i) {
        // a given ray's part up to its reach (the kernel marked the whole segment's volumes)
        const bool part = given && reach[i] < 1.0f;
        MfLine l{};
        if (part) {
            l = (*given)[i];
            for (float& d : l.d) d *= reach[i];
        }
        for (std::uint32_t w = 0; w < n_words; ++w)
            for (std::uint32_t b = 0, m = masks[std::size_t(i) * n_words + w] & in_pass[w]; m; ++b, m >>= 1)
                if ((m & 1u) && (!part || mf_segment_meets_box(l.o, l.d, ps.groups[32 * w + b].volume_min,
                                                               ps.groups[32 * w + b].volume_max)))
                    tasks.push_back(MfDynamicTask{i, 32 * w + b});
    }
}

void LineBatcher::Impl::run_lines(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    const auto t0 = std::chrono::steady_clock::now();
    if (given) {
        d_given.upload(*given);
        d_given_from.upload(*given_from);
    }
    launch_static(first, n);
    times.intersect += seconds_since(t0);

    // static lists, sorted; overflowing lines redone by the reference
    const auto t1 = std::chrono::steady_clock::now();
    // the hits read where the kernel wrote them: only each line's own (no copy on a CPU)
    double redo = 0.0;
    d_hits.read_mapped(std::size_t(n) * kStaticCap,
                       [&](const MfHit* h) { redo = assemble_static(first, n, h, kStaticCap, out); });
    if (given) reach_of_given(n, out);
    make_dynamic_tasks(n);
    double merge = seconds_since(t1) - redo;
    times.intersect += redo;

    // dynamic hits, labelled with their frame
    out.dynamic_offsets.assign(n + 1, 0);
    out.dynamic_hits.clear();
    if (!tasks.empty()) merge += run_dynamic(first, n, out, times);
    times.merge += merge;
}

// The tasks in launches of about kDynamicSlots (task, frame) pairs; each launch's hits counted
// by task (the tasks are in line order), then gathered line by line and sorted by frame and
// along the line. Returns the seconds of that gathering.
double LineBatcher::Impl::run_dynamic(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    double merge = 0.0;
    const cl_uint use_given = !given ? 0u : given_frames ? MF_GIVEN_EACH_AT_ITS_FRAME : MF_GIVEN_AT_EVERY_FRAME;
    if (given_frames) d_given_frames.upload(*given_frames);
    if (given) d_given_reach.upload(reach);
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
        const auto t2 = std::chrono::steady_clock::now();
        const std::size_t nt = std::min(per_launch, tasks.size() - t_begin);
        d_tasks.upload(tasks.data() + t_begin, nt);
        d_dyn_scratch.reserve(nt * kDynamicCap);
        const std::uint32_t found = append_frame_hits([&](cl_uint capacity) {
            k_dynamic.set("prm", scene.prm.get());
            k_dynamic.set("first_line", static_cast<cl_ulong>(first));
            k_dynamic.set("tasks", d_tasks.get());
            k_dynamic.set("n_tasks", static_cast<cl_uint>(nt));
            k_dynamic.set("n_frames", static_cast<cl_uint>(n_frames));
            k_dynamic.set("frame_offset", static_cast<cl_uint>(frame_offset));
            k_dynamic.set("groups", scene.groups.get());
            k_dynamic.set("inverse", scene.inverse.get());
            k_dynamic.set("frame_boxes", scene.frame_boxes.get());
            k_dynamic.set("block_boxes", scene.block_boxes.get());
            k_dynamic.set("nodes", scene.group_nodes.get());
            k_dynamic.set("tris", scene.group_tris.get());
            k_dynamic.set("cells", scene.group_cells.get());
            k_dynamic.set("cap", kDynamicCap);
            k_dynamic.set("scratch", d_dyn_scratch.get());
            k_dynamic.set("capacity", capacity);
            k_dynamic.set("out", d_frame_hits.get());
            k_dynamic.set("n_out", d_n_frame_hits.get());
            k_dynamic.set("given", d_given.get());
            k_dynamic.set("use_given", use_given);
            k_dynamic.set("given_frame", d_given_frames.get());
            k_dynamic.set("given_reach", d_given_reach.get());
            k_dynamic.set("given_from", d_given_from.get());
            cl.queue().enqueueNDRangeKernel(k_dynamic.kernel(), cl::NullRange,
                                            cl::NDRange(round_up(nt, 16)), cl::NDRange(16));
        }, out);
        times.intersect += seconds_since(t2);

        const auto t3 = std::chrono::steady_clock::now();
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
                const MfAffine& inv = ps.tables_of(task.group).inverse[std::size_t(frame_offset) + fh.frame];
                const MfLine line = line_of(first, task.line);
                float o[3], d[3];
                mf_apply_affine(&inv, line.o, 1.0f, o);
                mf_apply_affine(&inv, line.d, 0.0f, d);
                scratch.clear();
                reference_all_hits(g.bvh, o, d, scratch);
                // a given ray was met only up to its first place: the reference, over the
                // whole segment, may find more (past the first place, where none matters)
                MFLM_CHECK(!given ? scratch.size() == fh.hit.patch_side : scratch.size() >= fh.hit.patch_side,
                           "line " << first + task.line << " frame " << fh.frame << ": kernel counted "
                                   << fh.hit.patch_side << " dynamic hits, reference " << scratch.size());
                for (const auto& hh : scratch) line_hits.push_back(FrameHit{fh.frame, hh});
                ++out.overflow_lines;
            }
        }
        merge += seconds_since(t3);
    }
    close_line(current_line);
    for (; next_line <= n; ++next_line)
        out.dynamic_offsets[next_line] = static_cast<std::uint32_t>(out.dynamic_hits.size());
    return merge;
}

}  // namespace mflm
