// export_job.cpp — the scene baked once (render/baked_scene.h), each frame's file written on its
// own thread and atomically (a frame file is whole or absent).
#include "pipeline/export_job.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "io/baked_gltf.h"
#include "pipeline/render_job.h"
#include "render/baked_scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/parallel.h"
#include "util/progress.h"

namespace mflm {

ExportResult run_export_job(const RadiosityAnimation& r, const ExportJob& job) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::pair<int, int> span = frames_asked(r, job.first_frame, job.last_frame);
    const int first = span.first, last = span.second;
    create_output_dir(job.output_dir);
    const BakedScene scene(r);
    if (scene.triangle_count() == 0) throw InputError("export: the animation has no patches to bake");
    const int n = last - first + 1;
    std::atomic<int> done{0};
    std::atomic<std::size_t> bytes{0}, clipped{0};
    Progress progress("export");
    const int file_first = r.first_frame;
    InterruptGuard interrupts;  // Ctrl-C stops between frames: every frame file written is whole
    auto bake = [&, radiance = std::vector<glm::vec3>(), colour = std::vector<glm::vec3>()](int i) mutable {
        if (interrupt_requested())
            throw Interrupted("export interrupted (signal " + std::to_string(interrupt_signal()) + ") after " +
                              std::to_string(done.load()) + " of " + std::to_string(n) + " frames");
        const int f = first + i - file_first;
        scene.radiance(f, radiance);
        colour.resize(radiance.size());
        std::size_t over = 0;
        for (std::size_t v = 0; v < radiance.size(); ++v) {
            const glm::vec3 c = radiance[v] * job.exposure;
            over += c.x > 1.0f || c.y > 1.0f || c.z > 1.0f;
            colour[v] = glm::clamp(c, 0.0f, 1.0f);
        }
        clipped += over;
        const std::vector<unsigned char> glb = baked_frame_glb(r, scene, f, colour, {}, &radiance);
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.glb", first + i);
        write_file_atomically((std::filesystem::path(job.output_dir) / name).string(), glb);
        bytes += glb.size();
    };
    run_items_on_threads(
        n, threads_for(job.threads, n), [&](int) { return bake; },
        [&](int d) {
            done = d;
            if (!job.quiet) progress.update(double(d) / double(n));
        });
    if (!job.quiet) progress.finish();
    ExportResult res;
    res.frames = n;
    res.vertices = scene.vertex_count();
    res.triangles = scene.triangle_count();
    res.bytes = bytes;
    res.clipped = double(clipped) / double(std::max<std::size_t>(1, scene.vertex_count() * std::size_t(n)));
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
