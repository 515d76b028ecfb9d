// line_batch.cpp — LineBatcher's set-up (the device scene, the kernels bound by name), the lines
// redone by the C++ reference when they have more hits than a kernel keeps, and the public calls.
// The launches are in sphere_lines.cpp and bundle_lines.cpp; no hit is ever dropped.
#include "engine/line_batch.h"

#include <algorithm>
#include <chrono>

#include "engine/line_batch_impl.h"
#include "engine/line_params.h"
#include "util/clock.h"
#include "util/error.h"

namespace mflm {

// the program every LineBatcher kernel comes from (kernels/intersect_lines.cl)
constexpr const char* kLineProgram = "intersect_lines";

LineBatcher::Impl::Impl(ClContext& c, const PatchScene& p, std::uint64_t seed, int fo, int nf,
                        std::uint32_t side)
    : cl(c), ps(p), prm(line_params(p, seed, side)), frame_offset(fo), n_frames(nf),
      n_words(static_cast<std::uint32_t>((p.groups.size() + 31) / 32)), scene(c, p, prm),
      d_hits(c, 1), d_dyn_scratch(c, 1), d_counts(c, 1), d_masks(c, 1),
      d_tasks(c, 1, CL_MEM_READ_ONLY), d_given(c, 1, CL_MEM_READ_ONLY), d_given_frames(c, 1, CL_MEM_READ_ONLY),
      d_given_reach(c, 1, CL_MEM_READ_ONLY), d_given_from(c, 1, CL_MEM_READ_ONLY),
      d_bundles(c, 1, CL_MEM_READ_ONLY), d_region_hits(c, 1), d_item_counts(c, 1),
      d_frame_hits(c, 1), d_n_frame_hits(c, 1) {
    MFLM_CHECK(fo >= 0 && nf >= 1 && fo + nf <= ps.state_count(),
               "frames " << fo << "+" << nf << " of " << ps.state_count());
    k_static = BoundKernel(cl.program(kLineProgram), "intersect_static",
                           {"prm", "first_line", "n", "nodes", "n_nodes", "tris", "cells", "cap", "hits",
                            "counts", "groups", "n_groups", "group_masks", "given", "use_given", "given_from"});
    k_dynamic = BoundKernel(cl.program(kLineProgram), "intersect_dynamic",
                            {"prm", "first_line", "tasks", "n_tasks", "n_frames", "frame_offset",
                             "groups", "inverse", "frame_boxes", "block_boxes", "nodes", "tris", "cells", "cap", "scratch",
                             "capacity", "out", "n_out", "given", "use_given", "given_frame", "given_reach",
                             "given_from"});
    if (side == 0) return;
    MFLM_CHECK(side <= 4096, "bundles of " << side << " x " << side << " lines");
    k_bundle_static = BoundKernel(cl.program(kLineProgram), "intersect_bundles_static",
                                  {"prm", "first", "n", "bundles", "n_bundles", "bundles_per_item",
                                   "rows_per_item", "nodes", "tris", "cells", "margin", "region_cap", "out",
                                   "n_out"});
    k_bundle_dynamic = BoundKernel(cl.program(kLineProgram), "intersect_bundles_dynamic",
                                   {"prm", "first", "n", "bundles", "n_bundles", "bundles_per_item",
                                    "nodes", "node_base", "tris", "tri_base", "cells", "cell_base", "forward", "inverse",
                                    "frame_base", "n_frames", "margin", "capacity", "out", "n_out"});
}

void LineBatcher::Impl::run(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times) {
    out.first_line = first;
    out.n = n;
    out.overflow_lines = 0;
    out.relaunches = 0;
    if (!given && prm.bundle_side > 0) run_bundles(first, n, out, times);
    else run_lines(first, n, out, times);
}

MfLine LineBatcher::Impl::line_of(std::uint64_t first, std::uint32_t i) const {
    return given ? (*given)[i] : mf_line(&prm, first + i);
}

double LineBatcher::Impl::assemble_static(std::uint64_t first, std::uint32_t n, const MfHit* h,
                                          std::uint32_t cap, BatchHits& out) {
    double redo = 0.0;
    out.static_offsets.assign(n + 1, 0);
    out.static_hits.clear();
    for (std::uint32_t i = 0; i < n; ++i) {
        const std::size_t begin = out.static_hits.size();
        if (counts[i] <= cap) {
            out.static_hits.insert(out.static_hits.end(), h + std::size_t(i) * cap,
                                   h + std::size_t(i) * cap + counts[i]);
        } else {  // every hit again from the C++ reference
            const auto r0 = std::chrono::steady_clock::now();
            const MfLine line = line_of(first, i);
            scratch.clear();
            reference_all_hits(ps.static_bvh, line.o, line.d, scratch);
            // a given ray's kernel kept its first place only: the reference may find more
            MFLM_CHECK(given ? scratch.size() >= counts[i] : scratch.size() == counts[i], "line " << first + i << ": kernel counted " << counts[i]
                                                            << " static hits, reference found "
                                                            << scratch.size());
            out.static_hits.insert(out.static_hits.end(), scratch.begin(), scratch.end());
            ++out.overflow_lines;
            redo += seconds_since(r0);
        }
        std::sort(out.static_hits.begin() + static_cast<std::ptrdiff_t>(begin), out.static_hits.end(),
                  [](const MfHit& a, const MfHit& b) { return hit_before(a, b); });
        out.static_offsets[i + 1] = static_cast<std::uint32_t>(out.static_hits.size());
    }
    return redo;
}

LineBatcher::LineBatcher(ClContext& cl, const PatchScene& ps, std::uint64_t seed,
                         int frame_offset, int n_frames, std::uint32_t bundle_side)
    : impl_(std::make_unique<Impl>(cl, ps, seed, frame_offset, n_frames, bundle_side)) {}
LineBatcher::~LineBatcher() = default;

void LineBatcher::build_programs(ClContext& cl) {
    cl.program(kLineProgram);
}

void LineBatcher::run(std::uint64_t first_line, std::uint32_t n, BatchHits& out,
                      StageTimes& times) {
    impl_->given = nullptr;
    impl_->run(first_line, n, out, times);
}

void LineBatcher::run_given(const std::vector<MfLine>& lines, const std::vector<std::uint32_t>& from,
                            BatchHits& out, StageTimes& times, const std::vector<std::uint32_t>* frames) {
    MFLM_CHECK(lines.size() <= 0xffffffffu, lines.size() << " lines in one batch");
    MFLM_CHECK(!frames || frames->size() == lines.size(), frames->size() << " frames for " << lines.size() << " rays");
    MFLM_CHECK(from.size() == lines.size(), from.size() << " sources for " << lines.size() << " rays");
    impl_->given = &lines;
    impl_->given_frames = frames;
    impl_->given_from = &from;
    auto clear = [&] {
        impl_->given = nullptr;
        impl_->given_frames = nullptr;
        impl_->given_from = nullptr;
    };
    try {
        impl_->run(0, static_cast<std::uint32_t>(lines.size()), out, times);
    } catch (...) {
        clear();
        throw;
    }
    clear();
}

}  // namespace mflm
