// line_batch.cpp — drives intersect_static.cl and intersect_dynamic.cl over a batch of lines and
// turns their output into sorted per-line hit lists; lines with more hits than the kernels' caps
// are redone exactly by the C++ reference, so no hit is ever dropped.
#include "engine/line_batch.h"

#include <algorithm>
#include <chrono>

#include "util/error.h"

namespace mflm {
namespace {

constexpr std::uint32_t kStaticCap = 32;
constexpr std::uint32_t kDynamicCap = 8;
constexpr std::size_t kDynamicSlots = std::size_t(1) << 19;  // (task, frame) slots per launch

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

}  // namespace

MfLineParams line_params(const PatchScene& ps, std::uint64_t seed) {
    MfLineParams p{};
    for (int a = 0; a < 3; ++a) {
        p.centre[a] = ps.centre[a];
        p.box_min[a] = ps.box_min[a];
        p.box_max[a] = ps.box_max[a];
    }
    p.radius = ps.radius;
    p.seed_lo = static_cast<mf_u32>(seed & 0xffffffffu);
    p.seed_hi = static_cast<mf_u32>(seed >> 32);
    return p;
}

struct LineBatcher::Impl {
    ClContext& cl;
    const PatchScene& ps;
    MfLineParams prm;
    int frame_offset, n_frames;
    std::uint32_t n_words;
    cl::Kernel k_static, k_dynamic;
    DeviceBuffer<MfLineParams> d_prm;
    DeviceBuffer<MfWideNode> d_static_nodes, d_group_nodes;
    std::size_t n_static_nodes = 0;
    DeviceBuffer<MfTriangle> d_static_tris, d_group_tris;
    DeviceBuffer<MfMotionGroup> d_groups;
    DeviceBuffer<MfAffine> d_inverse;
    DeviceBuffer<float> d_frame_boxes;
    DeviceBuffer<MfHit> d_hits, d_dyn_hits;
    DeviceBuffer<std::uint32_t> d_counts, d_masks, d_dyn_counts;
    DeviceBuffer<MfDynamicTask> d_tasks;
    DeviceBuffer<MfLine> d_given;
    const std::vector<MfLine>* given = nullptr;  // set while run_given works
    std::vector<MfMotionGroup> groups;
    // host scratch
    std::vector<std::uint32_t> counts, masks, dyn_counts;
    std::vector<MfHit> hits, dyn_hits, scratch;
    std::vector<MfDynamicTask> tasks;

    Impl(ClContext& c, const PatchScene& p, std::uint64_t seed, int fo, int nf)
        : cl(c), ps(p), prm(line_params(p, seed)), frame_offset(fo), n_frames(nf),
          n_words(static_cast<std::uint32_t>((p.groups.size() + 31) / 32)),
          d_prm(c, 1, CL_MEM_READ_ONLY), d_static_nodes(c, 1, CL_MEM_READ_ONLY),
          d_group_nodes(c, 1, CL_MEM_READ_ONLY), d_static_tris(c, 1, CL_MEM_READ_ONLY),
          d_group_tris(c, 1, CL_MEM_READ_ONLY), d_groups(c, 1, CL_MEM_READ_ONLY),
          d_inverse(c, 1, CL_MEM_READ_ONLY), d_frame_boxes(c, 1, CL_MEM_READ_ONLY),
          d_hits(c, 1), d_dyn_hits(c, 1), d_counts(c, 1), d_masks(c, 1), d_dyn_counts(c, 1),
          d_tasks(c, 1, CL_MEM_READ_ONLY), d_given(c, 1, CL_MEM_READ_ONLY) {
        MFLM_CHECK(fo >= 0 && nf >= 1 && fo + nf <= ps.frames.count(),
                   "frames " << fo << "+" << nf << " of " << ps.frames.count());
        k_static = cl::Kernel(cl.program("intersect_static"), "intersect_static");
        k_dynamic = cl::Kernel(cl.program("intersect_dynamic"), "intersect_dynamic");
        d_prm.upload(&prm, 1);
        {
            const std::vector<MfWideNode> wide = widen_bvh(ps.static_bvh);
            n_static_nodes = wide.size();
            d_static_nodes.upload(wide);
        }
        d_static_tris.upload(ps.static_bvh.triangles);
        std::vector<MfWideNode> gnodes;
        std::vector<MfTriangle> gtris;
        std::vector<MfAffine> inv;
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
            inv.insert(inv.end(), g.inverse.begin(), g.inverse.end());
            boxes.insert(boxes.end(), g.frame_boxes.begin(), g.frame_boxes.end());
            groups.push_back(mg);
        }
        d_groups.upload(groups);
        d_group_nodes.upload(gnodes);
        d_group_tris.upload(gtris);
        d_inverse.upload(inv);
        d_frame_boxes.upload(boxes);
    }

    MfLine line_of(std::uint64_t first, std::uint32_t i) const {
        return given ? (*given)[i] : mf_global_line(&prm, first + i);
    }

    void run(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
        auto t0 = std::chrono::steady_clock::now();
        const cl_uint use_given = given ? 1u : 0u;
        if (given) d_given.upload(*given);
        out.first_line = first;
        out.n = n;
        out.overflow_lines = 0;
        d_hits.reserve(std::size_t(n) * kStaticCap);
        d_counts.reserve(n);
        d_masks.reserve(std::size_t(n) * std::max(n_words, 1u));
        k_static.setArg(0, d_prm.get());
        k_static.setArg(1, static_cast<cl_ulong>(first));
        k_static.setArg(2, n);
        k_static.setArg(3, d_static_nodes.get());
        k_static.setArg(4, static_cast<cl_uint>(n_static_nodes));
        k_static.setArg(5, d_static_tris.get());
        k_static.setArg(6, kStaticCap);
        k_static.setArg(7, d_hits.get());
        k_static.setArg(8, d_counts.get());
        k_static.setArg(9, d_groups.get());
        k_static.setArg(10, static_cast<cl_uint>(groups.size()));
        k_static.setArg(11, d_masks.get());
        k_static.setArg(12, d_given.get());
        k_static.setArg(13, use_given);
        // fixed work-group sizes: PoCL generates code per local size, so one size means one build
        cl.queue().enqueueNDRangeKernel(k_static, cl::NullRange, cl::NDRange(round_up(n, 64)),
                                        cl::NDRange(64));
        counts.resize(n);
        hits.resize(std::size_t(n) * kStaticCap);
        masks.resize(std::size_t(n) * n_words);
        d_counts.download(counts.data(), n);
        d_hits.download(hits.data(), hits.size());
        d_masks.download(masks.data(), masks.size());
        times.intersect += seconds_since(t0);

        // static lists, sorted; overflowing lines redone by the reference
        auto t1 = std::chrono::steady_clock::now();
        double redo = 0.0;
        out.static_offsets.assign(n + 1, 0);
        out.static_hits.clear();
        for (std::uint32_t i = 0; i < n; ++i) {
            std::size_t begin = out.static_hits.size();
            if (counts[i] <= kStaticCap) {
                out.static_hits.insert(out.static_hits.end(), hits.begin() + std::size_t(i) * kStaticCap,
                                       hits.begin() + std::size_t(i) * kStaticCap + counts[i]);
            } else {
                auto r0 = std::chrono::steady_clock::now();
                MfLine line = line_of(first, i);
                scratch.clear();
                reference_all_hits(ps.static_bvh, line.o, line.d, scratch);
                MFLM_CHECK(scratch.size() == counts[i],
                           "line " << first + i << ": kernel counted " << counts[i]
                                   << " static hits, reference found " << scratch.size());
                out.static_hits.insert(out.static_hits.end(), scratch.begin(), scratch.end());
                ++out.overflow_lines;
                redo += seconds_since(r0);
            }
            std::sort(out.static_hits.begin() + static_cast<std::ptrdiff_t>(begin),
                      out.static_hits.end(), hit_before);
            out.static_offsets[i + 1] = static_cast<std::uint32_t>(out.static_hits.size());
        }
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
            std::sort(line_hits.begin(), line_hits.end(), [](const FrameHit& a, const FrameHit& b) {
                if (a.frame != b.frame) return a.frame < b.frame;
                return hit_before(a.hit, b.hit);
            });
            for (; next_line <= line; ++next_line)
                out.dynamic_offsets[next_line] = static_cast<std::uint32_t>(out.dynamic_hits.size());
            out.dynamic_hits.insert(out.dynamic_hits.end(), line_hits.begin(), line_hits.end());
            line_hits.clear();
        };
        for (std::size_t t_begin = 0; t_begin < tasks.size(); t_begin += per_launch) {
            auto t2 = std::chrono::steady_clock::now();
            const std::size_t nt = std::min(per_launch, tasks.size() - t_begin);
            const std::size_t slots = nt * std::size_t(n_frames);
            d_tasks.upload(tasks.data() + t_begin, nt);
            d_dyn_counts.reserve(slots);
            d_dyn_hits.reserve(slots * kDynamicCap);
            k_dynamic.setArg(0, d_prm.get());
            k_dynamic.setArg(1, static_cast<cl_ulong>(first));
            k_dynamic.setArg(2, d_tasks.get());
            k_dynamic.setArg(3, static_cast<cl_uint>(nt));
            k_dynamic.setArg(4, static_cast<cl_uint>(n_frames));
            k_dynamic.setArg(5, static_cast<cl_uint>(frame_offset));
            k_dynamic.setArg(6, d_groups.get());
            k_dynamic.setArg(7, d_inverse.get());
            k_dynamic.setArg(8, d_frame_boxes.get());
            k_dynamic.setArg(9, d_group_nodes.get());
            k_dynamic.setArg(10, d_group_tris.get());
            k_dynamic.setArg(11, kDynamicCap);
            k_dynamic.setArg(12, d_dyn_hits.get());
            k_dynamic.setArg(13, d_dyn_counts.get());
            k_dynamic.setArg(14, d_given.get());
            k_dynamic.setArg(15, use_given);
            cl.queue().enqueueNDRangeKernel(k_dynamic, cl::NullRange,
                                            cl::NDRange(round_up(nt, 16), std::size_t(n_frames)),
                                            cl::NDRange(16, 1));
            dyn_counts.resize(slots);
            dyn_hits.resize(slots * kDynamicCap);
            d_dyn_counts.download(dyn_counts.data(), slots);
            d_dyn_hits.download(dyn_hits.data(), dyn_hits.size());
            times.intersect += seconds_since(t2);

            auto t3 = std::chrono::steady_clock::now();
            for (std::size_t tk = 0; tk < nt; ++tk) {
                const MfDynamicTask& task = tasks[t_begin + tk];
                if (task.line != current_line) {
                    close_line(current_line);
                    current_line = task.line;
                }
                for (int f = 0; f < n_frames; ++f) {
                    std::size_t slot = tk * std::size_t(n_frames) + std::size_t(f);
                    std::uint32_t c = dyn_counts[slot];
                    if (c == 0) continue;
                    if (c <= kDynamicCap) {
                        for (std::uint32_t h = 0; h < c; ++h)
                            line_hits.push_back(
                                FrameHit{static_cast<std::uint32_t>(f), dyn_hits[slot * kDynamicCap + h]});
                        continue;
                    }
                    const MotionGroup& g = ps.groups[task.group];
                    const MfAffine& inv = g.inverse[std::size_t(frame_offset + f)];
                    MfLine line = line_of(first, task.line);
                    float o[3], d[3];
                    mf_apply_affine(&inv, line.o, 1.0f, o);
                    mf_apply_affine(&inv, line.d, 0.0f, d);
                    scratch.clear();
                    reference_all_hits(g.bvh, o, d, scratch);
                    MFLM_CHECK(scratch.size() == c, "line " << first + task.line << " frame " << f
                                                            << ": kernel counted " << c
                                                            << " dynamic hits, reference "
                                                            << scratch.size());
                    for (const auto& h : scratch)
                        line_hits.push_back(FrameHit{static_cast<std::uint32_t>(f), h});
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
                         int frame_offset, int n_frames)
    : impl_(std::make_unique<Impl>(cl, ps, seed, frame_offset, n_frames)) {}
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
