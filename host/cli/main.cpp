// main.cpp — the mflm command line: parses options, runs a command, maps errors to exit codes
// (0 success, 2 bad input or usage, 1 anything else).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cl/cl_context.h"
#include "io/radani.h"
#include "io/stats_json.h"
#include "pipeline/render_job.h"
#include "pipeline/solve_job.h"
#include "study/study.h"
#include "util/error.h"
#include "util/memory.h"
#include "util/parse.h"
#include "util/version.h"

namespace {

using namespace mflm;

void check_output_file(const std::string& path) {
    namespace fs = std::filesystem;
    fs::path p(path);
    fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw InputError("-o " + path + ": the directory " + dir.string() + " does not exist");
    if (fs::is_directory(p)) throw InputError("-o " + path + ": is a directory");
}

// data/cornell_box.gltf of the source tree, or beside the executable's parent (build/mflm).
std::string default_scene_path(const char* argv0) {
    namespace fs = std::filesystem;
    const fs::path built = fs::path(MFLM_SOURCE_DIR) / "data" / "cornell_box.gltf";
    if (fs::exists(built)) return built.string();
    std::error_code ec;
    fs::path exe = fs::canonical(fs::path(argv0), ec);
    fs::path near = exe.parent_path().parent_path() / "data" / "cornell_box.gltf";
    if (!ec && fs::exists(near)) return near.string();
    throw InputError("the default scene data/cornell_box.gltf was not found; name a scene");
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"mflm — radiosity animations with the Multi-Frame Lighting Method"};
    app.set_version_flag("--version", std::string(kMflmVersion));
    app.require_subcommand(1);

    // solve (and run, which takes the same options)
    std::string scene_path, out_path, lines_text = "1M", frames_text, device;
    std::uint64_t seed = 1;
    float fps = 24.0f, patch_size = 0.0f;
    bool independent = false;
    int threads = 0;
    double first_shot = SolveOptions{}.first_shot;
    int error_batches = SolveOptions{}.error_batches;
    std::string group_text, transfer_text = "multipath";
    double checkpoint_every = 60.0;
    bool resume = false;
    std::vector<CLI::Option*> frames_options;  // given at all (an empty range is an error)
    std::string lines_from_text = "sphere";
    std::uint32_t bundle_side = SolveOptions{}.bundle_side;
    auto parse_lines_from = [&]() {
        if (lines_from_text == "sphere") return LineSource::Sphere;
        if (lines_from_text != "bundles")
            throw UsageError("--lines-from '" + lines_from_text + "': use sphere or bundles");
        if (bundle_side == 1 || bundle_side > 4096)
            throw UsageError("--bundle-side must be from 2 to 4096 (0: about a patch a cell)");
        return LineSource::Bundles;
    };
    std::string scene_choice;
    auto add_solve_options = [&](CLI::App* cmd) {
        cmd->add_option("--lines", lines_text, "global lines (200000, 2e5, 200k, 2M)");
        cmd->add_option("--scene", scene_choice,
                        "the glTF scene to solve, by index or name (default: the file's)");
        cmd->add_option("--lines-from", lines_from_text,
                        "how the lines are made: sphere (through two uniform points on the "
                        "bounding sphere) or bundles (parallel lines on a grid, one random "
                        "direction per bundle)");
        cmd->add_option("--bundle-side", bundle_side,
                        "bundles: lines per side of each bundle's square grid (0, the default: "
                        "cells about a patch wide)");
        cmd->add_option("--seed", seed, "random seed");
        frames_options.push_back(
            cmd->add_option("--frames", frames_text, "frames A-B or a single frame"));
        cmd->add_option("--fps", fps, "frames per second (frame f is at t = f / fps)");
        cmd->add_option("--patch-size", patch_size, "largest patch edge, in scene units");
        cmd->add_flag("--independent", independent,
                      "solve every frame on its own with the same lines (the baseline)");
        cmd->add_option("--device", device, "OpenCL device: cpu, gpu, P:D or a name part");
        cmd->add_option("--threads", threads,
                        "threads for the transfer, the renderer and PoCL's CPU device (0 = all; "
                        "the transfer then takes one per 24 frames solved together)");
        cmd->add_option("--first-shot", first_shot,
                        "rays shot from static emitters first, as a fraction of --lines (0 = none)");
        cmd->add_option("--group", group_text,
                        "solve the frames in groups of K frames (or auto: the knee of the cost "
                        "per frame), each with the same lines");
        cmd->add_option("--transfer", transfer_text,
                        "multipath (global multi-path, one pass) or jacobi (global transfer "
                        "iterations over the same lines)");
        cmd->add_option("--error-batches", error_batches,
                        "independent chains of lines whose spread gives each patch's standard "
                        "error (1 = one chain, no estimate)");
        cmd->add_option("--checkpoint-every", checkpoint_every,
                        "seconds between checkpoints (OUT.radani.partial; 0 = only when "
                        "interrupted)");
        cmd->add_flag("--resume", resume,
                      "go on from the checkpoint of an interrupted solve with the same options");
    };
    auto* solve_cmd = app.add_subcommand("solve", "solve the radiosity of every frame of a scene");
    solve_cmd->add_option("scene", scene_path, "glTF 2.0 scene (.gltf or .glb)")->required();
    solve_cmd->add_option("-o", out_path, "output .radani file")->required();
    add_solve_options(solve_cmd);
    std::string profile_path;
    solve_cmd->add_option("--profile", profile_path,
                          "write seconds per stage and counts to this JSON file");

    // render (and run)
    std::string radani_path, camera_name, size_text, format = "png";
    double exposure = 0.0;
    int supersampling = 3;
    auto add_render_options = [&](CLI::App* cmd) {
        cmd->add_option("--camera", camera_name, "glTF camera name (default: the first camera)");
        cmd->add_option("--size", size_text, "image size WxH (default 640 wide, camera aspect)");
        cmd->add_option("--format", format, "png (tone-mapped sRGB) or exr (linear radiance)");
        cmd->add_option("--exposure", exposure,
                        "multiplier on radiance before the tone map (default: one automatic "
                        "exposure for the whole sequence)");
        cmd->add_option("--supersampling", supersampling, "samples per pixel side (default 3)");
    };
    auto* render_cmd = app.add_subcommand("render", "render a .radani animation to frames");
    render_cmd->add_option("radani", radani_path, ".radani file")->required();
    std::string render_dir;
    render_cmd->add_option("-o", render_dir, "output directory")->required();
    add_render_options(render_cmd);
    std::string render_frames;
    auto* render_frames_option =
        render_cmd->add_option("--frames", render_frames, "frames A-B or a single frame");
    render_cmd->add_option("--threads", threads, "render threads (0 = all cores)");

    auto* run_cmd = app.add_subcommand("run", "solve and render in one go");
    std::string run_scene, run_dir;
    run_cmd->add_option("scene", run_scene, "glTF 2.0 scene (default: data/cornell_box.gltf)");
    run_cmd->add_option("-o", run_dir, "output directory")->required();
    add_solve_options(run_cmd);
    add_render_options(run_cmd);

    // study
    auto* study_cmd = app.add_subcommand("study", "run time against error over lines and frames");
    std::string study_scene, study_dir, study_lines = "1e4,1e5,1e6", study_frames,
                study_reference = "auto";
    int study_seeds = 1;
    study_cmd->add_option("scene", study_scene, "glTF 2.0 scene")->required();
    study_cmd->add_option("-o", study_dir, "output directory (study.csv and PNG figures)")->required();
    study_cmd->add_option("--lines", study_lines, "line counts, e.g. 1e4,1e5,1e6");
    study_cmd->add_option("--scene", scene_choice,
                          "the glTF scene to study, by index or name (default: the file's)");
    study_cmd->add_option("--frames-together", study_frames,
                          "how many frames one solve covers, e.g. 1,2,4,8,16,32,60 (the default, "
                          "capped at the scene's frames)");
    study_cmd->add_option("--seeds", study_seeds, "repeats with seeds 1..N");
    std::string study_transfers = "multipath";
    study_cmd->add_option("--transfers", study_transfers,
                          "transfer rules to compare: multipath, jacobi or multipath,jacobi");
    study_cmd->add_option("--reference", study_reference,
                          "auto (analytic when known, else a converged solve, cached) or a .radani");
    study_cmd->add_option("--patch-size", patch_size, "largest patch edge, in scene units");
    study_cmd->add_option("--first-shot", first_shot, "first-shot rays as a fraction of --lines");
    study_cmd->add_option("--device", device, "OpenCL device");
    study_cmd->add_option("--fps", fps, "frames per second");
    study_cmd->add_option("--lines-from", lines_from_text,
                          "the sweep's lines: sphere or bundles (a converged reference always "
                          "uses sphere lines)");
    study_cmd->add_option("--bundle-side", bundle_side,
                          "bundles: lines per side of each grid (0: cells about a patch wide)");

    // stats
    auto* stats_cmd = app.add_subcommand("stats", "print the figures of a .radani file");
    std::string stats_path;
    bool json = false, patches = false;
    stats_cmd->add_option("radani", stats_path, ".radani file")->required();
    stats_cmd->add_flag("--json", json, "print one JSON object")->required();
    stats_cmd->add_flag("--patches", patches, "add every patch's radiosity");

    // devices
    auto* devices_cmd = app.add_subcommand("devices", "list the OpenCL devices");

    try {
        // a first word that is no command gets named (CLI11 would only say one is required)
        if (argc > 1 && argv[1][0] != '-') {
            bool known = false;
            for (const auto* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
            if (!known) {
                std::fprintf(stderr,
                             "mflm: unknown command '%s' (commands: solve, stats, render, run, "
                             "study, devices; see mflm --help)\n",
                             argv[1]);
                return 2;
            }
        }
        try {
            app.parse(argc, argv);
        } catch (const CLI::CallForHelp& e) {
            return app.exit(e);
        } catch (const CLI::CallForAllHelp& e) {
            return app.exit(e);
        } catch (const CLI::CallForVersion& e) {
            return app.exit(e);
        } catch (const CLI::ParseError& e) {
            std::fprintf(stderr, "mflm: %s (see mflm --help)\n", e.what());
            return 2;
        }
        auto make_solve_job = [&](const std::string& scene, const std::string& out) {
            SolveJob job;
            job.scene_path = scene;
            job.scene_choice = scene_choice;
            job.output_path = out;
            job.fps = fps;
            if (patch_size < 0.0f) throw UsageError("--patch-size must be positive");
            job.patch_size = patch_size;
            job.device = device;
            job.solve.lines = parse_count(lines_text, "--lines");
            job.solve.lines_from = parse_lines_from();
            job.solve.bundle_side = bundle_side;
            job.solve.seed = seed;
            job.solve.independent = independent;
            if (threads < 0) throw UsageError("--threads must be 0 or more");
            job.solve.threads = threads;
            // PoCL reads its thread count once, when the platform starts: before any OpenCL call
            if (threads > 0) ::setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(threads).c_str(), 0);
            job.solve.first_shot = first_shot;
            job.solve.error_batches = error_batches;
            if (!(checkpoint_every >= 0.0)) throw UsageError("--checkpoint-every must be 0 or more seconds");
            job.checkpoint_every = checkpoint_every;
            job.resume = resume;
            if (transfer_text == "jacobi") job.solve.transfer = TransferRule::Jacobi;
            else if (transfer_text != "multipath")
                throw UsageError("--transfer '" + transfer_text + "': use multipath or jacobi");
            if (group_text == "auto") {
                job.group_auto = true;
            } else if (!group_text.empty()) {
                const std::uint64_t g = parse_count(group_text, "--group");
                if (g > 1000000) throw UsageError("--group '" + group_text + "' is too large");
                job.solve.group = static_cast<int>(g);
            }
            bool frames_given = false;
            for (auto* o : frames_options) frames_given = frames_given || o->count() > 0;
            if (frames_given) {
                auto r = parse_frame_range(frames_text, "--frames");
                job.first_frame = r.first;
                job.last_frame = r.second;
            }
            return job;
        };
        auto report_solve = [&](const SolveJobResult& res, const std::string& out) {
            const auto& s = res.solution;
            std::fprintf(stderr,
                         "solved %d frames with %llu lines in %.2fs on %s "
                         "(first shot %.2fs, intersect %.2fs, merge %.2fs, transfer %.2fs; "
                         "counters %.1f MB, peak memory %.1f MB); wrote %s\n",
                         s.frames.count(), static_cast<unsigned long long>(s.lines),
                         res.seconds_total, res.device_name.c_str(), s.times.first_shot, s.times.intersect,
                         s.times.merge, s.times.transfer, double(s.counter_bytes) / 1e6,
                         double(peak_rss_bytes()) / 1e6, out.c_str());
        };
        auto make_render_job = [&](const std::string& dir) {
            RenderJob job;
            job.output_dir = dir;
            job.camera = camera_name;
            if (!size_text.empty()) parse_size(size_text, &job.width, &job.height);
            job.format = format;
            if (exposure < 0.0) throw UsageError("--exposure must be positive");
            if (exposure > 0.0) job.exposure = static_cast<float>(exposure);
            if (supersampling < 1 || supersampling > 8)
                throw UsageError("--supersampling must be from 1 to 8");
            job.supersampling = supersampling;
            job.threads = threads;
            return job;
        };
        auto report_render = [&](const RenderResult& rr, const std::string& dir) {
            std::fprintf(stderr, "rendered %d frames (camera %s, exposure %.3g) in %.2fs into %s\n",
                         rr.frames, rr.camera.c_str(), double(rr.exposure), rr.seconds, dir.c_str());
        };
        if (solve_cmd->parsed()) {
            SolveJob job = make_solve_job(scene_path, out_path);
            check_output_file(out_path);
            job.checkpoint_path = out_path + ".partial";
            if (!profile_path.empty()) {
                check_output_file(profile_path);
                job.profile_path = profile_path;
            }
            report_solve(run_solve_job(job), out_path);
            return 0;
        }
        if (render_cmd->parsed()) {
            Radani r = read_radani(radani_path);
            RenderJob job = make_render_job(render_dir);
            if (render_frames_option->count() > 0) {
                auto fr = parse_frame_range(render_frames, "--frames");
                job.first_frame = fr.first;
                job.last_frame = fr.second;
            }
            report_render(run_render_job(r, job), render_dir);
            return 0;
        }
        if (run_cmd->parsed()) {
            std::string scene = run_scene.empty() ? default_scene_path(argv[0]) : run_scene;
            RenderJob rjob = make_render_job(run_dir);  // options checked before the solve
            if (format != "png" && format != "exr")
                throw UsageError("--format '" + format + "': use png or exr");
            const std::string out = (std::filesystem::path(run_dir) /
                                     (std::filesystem::path(scene).stem().string() + ".radani"))
                                        .string();
            // solve first, so bad input leaves no output directory behind
            SolveJob job = make_solve_job(scene, "");
            job.checkpoint_path = out + ".partial";
            SolveJobResult res = run_solve_job(job);
            std::error_code ec;
            std::filesystem::create_directories(run_dir, ec);
            if (!std::filesystem::is_directory(run_dir))
                throw EnvironmentError("-o " + run_dir + ": cannot create the output directory");
            write_radani(res.radani, out);
            std::filesystem::remove(job.checkpoint_path, ec);
            report_solve(res, out);
            report_render(run_render_job(res.radani, rjob), run_dir);
            std::fprintf(stderr, "frames are in %s/frame_NNNN.%s\n", run_dir.c_str(), format.c_str());
            return 0;
        }
        if (study_cmd->parsed()) {
            StudyOptions so;
            so.scene_path = study_scene;
            so.scene_choice = scene_choice;
            so.output_dir = study_dir;
            so.lines = parse_count_list(study_lines, "--lines");
            if (!study_frames.empty())
                so.frames_together = parse_int_list(study_frames, "--frames-together");
            so.seeds = study_seeds;
            so.transfers.clear();
            {
                std::stringstream ts(study_transfers);
                std::string t;
                while (std::getline(ts, t, ',')) so.transfers.push_back(t);
                if (so.transfers.empty()) throw UsageError("--transfers needs a rule");
            }
            so.reference = study_reference;
            so.patch_size = patch_size;
            so.first_shot = first_shot;
            so.device = device;
            so.fps = fps;
            so.lines_from = parse_lines_from();
            so.bundle_side = bundle_side;
            StudyResult res = run_study(so);
            char jump[32] = "n/a";
            if (res.group_jump >= 0.0) std::snprintf(jump, sizeof jump, "%.2g", res.group_jump);
            std::fprintf(stderr,
                         "study: %zu runs against the %s reference; error slope against lines "
                         "%.2f; jump at a group boundary %s; wrote %s/study.csv, summary.txt, "
                         "error_vs_lines.png, time_per_frame.png, error_vs_time.png\n",
                         res.rows.size(), res.reference_kind.c_str(), res.slope, jump,
                         study_dir.c_str());
            return 0;
        }
        if (stats_cmd->parsed()) {
            Radani r = read_radani(stats_path);
            std::cout << stats_json(r, patches) << "\n";
            return 0;
        }
        if (devices_cmd->parsed()) {
            for (const auto& line : ClContext::list_devices()) std::cout << line << "\n";
            return 0;
        }
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 130;
    } catch (const InputError& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 2;
    } catch (const EnvironmentError& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 2;
    } catch (const cl::Error& e) {
        std::fprintf(stderr, "mflm: OpenCL error %d in %s\n", e.err(), e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mflm: internal error: %s\n", e.what());
        return 1;
    }
    return 1;
}
