// main.cpp — the mflm command line: parses options, runs a command, maps errors to exit codes
// (0 success, 2 bad input or usage, 1 anything else).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "cl/cl_context.h"
#include "io/radani.h"
#include "io/stats_json.h"
#include "pipeline/solve_job.h"
#include "util/error.h"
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

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"mflm — radiosity animations with the Multi-Frame Lighting Method"};
    app.set_version_flag("--version", std::string(kMflmVersion));
    app.require_subcommand(1);

    // solve
    auto* solve_cmd = app.add_subcommand("solve", "solve the radiosity of every frame of a scene");
    std::string scene_path, out_path, lines_text = "1M", frames_text, device;
    std::uint64_t seed = 1;
    float fps = 24.0f, patch_size = 0.0f;
    bool independent = false;
    int threads = 0;
    solve_cmd->add_option("scene", scene_path, "glTF 2.0 scene (.gltf or .glb)")->required();
    solve_cmd->add_option("-o", out_path, "output .radani file")->required();
    solve_cmd->add_option("--lines", lines_text, "global lines (200000, 2e5, 200k, 2M)");
    solve_cmd->add_option("--seed", seed, "random seed");
    solve_cmd->add_option("--frames", frames_text, "frames A-B or a single frame");
    solve_cmd->add_option("--fps", fps, "frames per second (frame f is at t = f / fps)");
    solve_cmd->add_option("--patch-size", patch_size, "largest patch edge, in scene units");
    solve_cmd->add_flag("--independent", independent,
                        "solve every frame on its own with the same lines (the baseline)");
    solve_cmd->add_option("--device", device, "OpenCL device: cpu, gpu, P:D or a name part");
    solve_cmd->add_option("--threads", threads,
                          "threads for the transfer and for PoCL's CPU device (0 = all cores)");
    double first_shot = SolveOptions{}.first_shot;
    solve_cmd->add_option("--first-shot", first_shot,
                          "rays shot from static emitters first, as a fraction of --lines "
                          "(0 = none)");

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
        if (solve_cmd->parsed()) {
            SolveJob job;
            job.scene_path = scene_path;
            job.output_path = out_path;
            job.fps = fps;
            if (patch_size < 0.0f) throw UsageError("--patch-size must be positive");
            job.patch_size = patch_size;
            job.device = device;
            job.solve.lines = parse_count(lines_text, "--lines");
            job.solve.seed = seed;
            job.solve.independent = independent;
            if (threads < 0) throw UsageError("--threads must be 0 or more");
            job.solve.threads = threads;
            // PoCL reads its thread count once, when the platform starts: before any OpenCL call
            if (threads > 0) ::setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(threads).c_str(), 0);
            job.solve.first_shot = first_shot;
            if (!frames_text.empty()) {
                auto r = parse_frame_range(frames_text, "--frames");
                job.first_frame = r.first;
                job.last_frame = r.second;
            }
            check_output_file(out_path);
            auto res = run_solve_job(job);
            const auto& s = res.solution;
            std::fprintf(stderr,
                         "solved %d frames with %llu lines in %.2fs on %s "
                         "(first shot %.2fs, intersect %.2fs, merge %.2fs, transfer %.2fs); "
                         "wrote %s\n",
                         s.frames.count(), static_cast<unsigned long long>(s.lines),
                         res.seconds_total, res.device_name.c_str(), s.times.first_shot, s.times.intersect,
                         s.times.merge, s.times.transfer, out_path.c_str());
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
