// share_commands.cpp — export and view: a .radani animation baked into glTF files for other tools,
// and into a page a browser walks through.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/options.h"
#include "io/radani.h"
#include "pipeline/export_job.h"
#include "pipeline/view_job.h"

namespace mflm::cli {
namespace {

// What both commands take: the .radani, -o DIR and --frames A-B.
struct FileAndFrames {
    std::string radani, dir, frames;
    CLI::Option* frames_option = nullptr;
    void declare(CLI::App& cmd) {
        cmd.add_option("radani", radani, ".radani file")->required();
        cmd.add_option("-o", dir, "output directory")->required();
        frames_option = cmd.add_option("--frames", frames, "frames A-B or a single frame")->check(frame_range_form());
    }
    // the job's output folder and frames
    template <class Job>
    void into(Job& job) const {
        job.output_dir = dir;
        if (frames_option->count() == 0) return;
        const auto fr = frame_range_of(frames);
        job.first_frame = fr.first;
        job.last_frame = fr.second;
    }
};

}  // namespace

Command add_export_command(CLI::App& app) {
    struct State {
        FileAndFrames io;
        double exposure = 1.0;
        int threads = 0;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand(
        "export", "bake a .radani animation into glTF files (DIR/frame_NNNN.glb, the radiance as vertex colours)");
    st->io.declare(*cmd);
    cmd->add_option("--exposure", st->exposure,
                    "multiplier on the linear radiance B/pi written as COLOR_0 (default 1: the radiance itself)")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd->add_option("--threads", st->threads, "threads writing frames (0 = all this process may use)")->check(CLI::NonNegativeNumber);
    return {cmd, [st] {
                const RadiosityAnimation r = read_radani(st->io.radani);
                ExportJob job;
                st->io.into(job);
                job.exposure = float(st->exposure);
                job.threads = st->threads;
                const ExportResult res = run_export_job(r, job);
                std::fprintf(stderr, "exported %d frames (%zu vertices, %zu triangles each; %.1f MB) in %.2fs into %s/frame_NNNN.glb\n",
                             res.frames, res.vertices, res.triangles, double(res.bytes) / 1e6, res.seconds,
                             st->io.dir.c_str());
                if (res.clipped > 0.0)
                    std::fprintf(stderr, "note: %.2g%% of the vertex colours are over 1 at --exposure %g and clamped "
                                 "(glTF's COLOR_0 holds 0..1; _RADIANCE keeps the radiance unclamped)\n",
                                 100.0 * res.clipped, st->exposure);
                return 0;
            }};
}

Command add_view_command(CLI::App& app) {
    struct State {
        FileAndFrames io;
        double exposure = 0.0;
        std::string camera;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand(
        "view", "write a page to walk through a .radani animation in a browser (DIR/index.html)");
    st->io.declare(*cmd);
    cmd->add_option("--exposure", st->exposure,
                    "multiplier on radiance before the tone map (default: render's automatic exposure)")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd->add_option("--camera", st->camera, "glTF camera name the page follows (default: the first camera)");
    return {cmd, [st] {
                const RadiosityAnimation r = read_radani(st->io.radani);
                ViewJob job;
                st->io.into(job);
                if (st->exposure > 0.0) job.exposure = float(st->exposure);
                job.camera = st->camera;
                const ViewResult res = run_view_job(r, job);
                std::fprintf(stderr, "wrote the view of %d frames (%zu vertices, exposure %.3g; %.1f MB) in %.2fs: "
                             "serve %s (python3 -m http.server -d %s) and open index.html\n",
                             res.frames, res.vertices, double(res.exposure), double(res.bytes) / 1e6, res.seconds,
                             st->io.dir.c_str(), st->io.dir.c_str());
                return 0;
            }};
}

}  // namespace mflm::cli
