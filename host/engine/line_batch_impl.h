// line_batch_impl.h — inside LineBatcher (line_batch.h): the device scene, the four kernels bound
// by name, their buffers and the host's scratch. Shared by its three parts: line_batch.cpp (set-up,
// overflow, the public calls), sphere_lines.cpp (lines through the sphere and given rays:
// intersect_static.cl, intersect_dynamic.cl) and bundle_lines.cpp (intersect_bundles.cl).
#pragma once
#include <cstdint>
#include <vector>

#include "cl/kernel_args.h"
#include "engine/device_scene.h"
#include "engine/line_batch.h"

namespace mflm {

struct LineBatcher::Impl {
    Impl(ClContext& c, const PatchScene& p, std::uint64_t seed, int fo, int nf, std::uint32_t side);

    // Global lines [first, first + n) (or the given rays) into out.
    void run(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);

    // --- line_batch.cpp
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
    MfLine line_of(std::uint64_t first, std::uint32_t i) const;
    // The sorted static lists of lines first .. first + n - 1 from the kernel's hits (h: `cap`
    // per line, counts[] the true numbers); overflowing lines are redone by the C++ reference.
    // Returns the seconds the redoing took.
    double assemble_static(std::uint64_t first, std::uint32_t n, const MfHit* h, std::uint32_t cap,
                           BatchHits& out);

    // --- sphere_lines.cpp
    void run_lines(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);
    void launch_static(std::uint64_t first, std::uint32_t n);
    // given rays: each one's reach (reach[]) from its static hits, and the (ray, group) tasks
    // only for the motion volumes met before it
    void reach_of_given(std::uint32_t n, const BatchHits& out);
    void make_dynamic_tasks(std::uint32_t n);
    double run_dynamic(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);

    // --- bundle_lines.cpp
    void run_bundles(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);
    void bundle_static(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);
    void bundle_dynamic(std::uint64_t first, std::uint32_t n, BatchHits& out, StageTimes& times);
    void set_bundle_args(BoundKernel& k, std::uint64_t first, std::uint32_t n, std::size_t per_item);

    ClContext& cl;
    const PatchScene& ps;
    MfLineParams prm;
    int frame_offset, n_frames;
    std::uint32_t n_words;  // 32-bit words of a line's motion-group mask
    DeviceScene scene;
    BoundKernel k_static, k_dynamic, k_bundle_static, k_bundle_dynamic;
    // lines and given rays: each line's first static hits and their true count, the groups
    // whose motion volume it crosses, the (line, group) tasks of the dynamic kernel
    DeviceBuffer<MfHit> d_hits, d_dyn_scratch;
    DeviceBuffer<std::uint32_t> d_counts, d_masks;
    DeviceBuffer<MfDynamicTask> d_tasks;
    DeviceBuffer<MfLine> d_given;
    DeviceBuffer<std::uint32_t> d_given_frames;
    DeviceBuffer<float> d_given_reach;
    DeviceBuffer<std::uint32_t> d_given_from;
    const std::vector<MfLine>* given = nullptr;  // set while run_given works
    const std::vector<std::uint32_t>* given_frames = nullptr;  // and each ray's frame, when given
    const std::vector<std::uint32_t>* given_from = nullptr;    // each ray's source
    std::vector<float> reach;  // each given ray's reach: the dynamic hits up to it matter
    // bundles: the batch's bundles; each work-item's static hits in its own region, and how
    // many it found
    DeviceBuffer<MfBundle> d_bundles;
    DeviceBuffer<MfFrameHit> d_region_hits;
    DeviceBuffer<std::uint32_t> d_item_counts;
    std::size_t region_cap = 0;
    // the dynamic kernels' appended hits behind their counter
    DeviceBuffer<MfFrameHit> d_frame_hits;
    DeviceBuffer<std::uint32_t> d_n_frame_hits;
    // host scratch, kept from batch to batch
    std::vector<std::uint32_t> counts, masks, item_counts;
    std::vector<MfHit> scratch;
    std::vector<MfDynamicTask> tasks;
    std::vector<MfBundle> bundles;
    std::vector<MfFrameHit> frame_hits;
    std::vector<std::uint32_t> slot_start, bucket_at;
};

}  // namespace mflm
