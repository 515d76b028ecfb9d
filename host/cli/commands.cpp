// commands.cpp — solve, render, run, study, stats and devices: options in, a job run, one line
// of figures out.
#include "cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cl/cl_context.h"
#include "cli/options.h"
#include "io/radani.h"
#include "io/stats_json.h"
#include "pipeline/merge_job.h"
#include "pipeline/render_job.h"
#include "pipeline/submit_job.h"
#include "engine/line_plan.h"
#include "scene/gltf_scene.h"
#include "pipeline/solve_job.h"
#include "study/study.h"
#include "util/error.h"
#include "util/memory.h"

namespace mflm::cli {
namespace {

namespace fs = std::filesystem;

void check_output_file(const std::string& path) {
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(dir))
        throw InputError("-o " + path + ": the directory " + dir.string() + " does not exist");
    if (fs::is_directory(p)) throw InputError("-o " + path + ": is a directory");
}

void make_output_dir(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw EnvironmentError("-o " + dir + ": cannot create the output directory");
}

// data/cornell_box.gltf of the source tree, or beside the executable's parent (build/mflm).
std::string default_scene_path(const std::string& argv0) {
    const fs::path built = fs::path(MFLM_SOURCE_DIR) / "data" / "cornell_box.gltf";
    if (fs::exists(built)) return built.string();
    std::error_code ec;
    const fs::path exe = fs::canonical(fs::path(argv0), ec);
    const fs::path near = exe.parent_path().parent_path() / "data" / "cornell_box.gltf";
    if (!ec && fs::exists(near)) return near.string();
    throw InputError("the default scene data/cornell_box.gltf was not found; name a scene");
}

void report_solve(const SolveJobResult& res, const std::string& out) {
    const auto& s = res.solution;
    char chains[64] = "";
    if (s.chain_part())
        std::snprintf(chains, sizeof chains, " (chains %llu-%llu of %llu)", static_cast<unsigned long long>(s.first_chain),
                      static_cast<unsigned long long>(s.first_chain + std::uint64_t(s.error_batches) - 1),
                      static_cast<unsigned long long>(s.chains_total));
    std::fprintf(stderr,
                 "solved %d frames with %llu lines%s in %.2fs on %s (first shot %.2fs, intersect "
                 "%.2fs, merge %.2fs, transfer %.2fs; counters %.1f MB, peak memory %.1f MB); "
                 "wrote %s\n",
                 s.frames.count(), static_cast<unsigned long long>(s.lines), chains, res.seconds_total,
                 res.device_name.c_str(), s.times.first_shot, s.times.intersect, s.times.merge,
                 s.times.transfer, double(s.counter_bytes) / 1e6, double(peak_rss_bytes()) / 1e6,
                 out.c_str());
}

void report_render(const RenderResult& rr, const std::string& dir) {
    std::fprintf(stderr, "rendered %d frames (camera %s, exposure %.3g) in %.2fs into %s\n", rr.frames,
                 rr.camera.c_str(), double(rr.exposure), rr.seconds, dir.c_str());
}

}  // namespace

Command add_solve_command(CLI::App& app) {
    struct State {
        std::string scene, out, profile;
        SolveFlags flags;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("solve", "solve the radiosity of every frame of a scene");
    cmd->add_option("scene", st->scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    cmd->add_option("-o", st->out, "output .radani file")->required();
    add_solve_flags(*cmd, st->flags);
    st->flags.chains = cmd->add_option("--chains", st->flags.chains_text,
                                       "solve chains I-J (0-based) of the --error-batches chains only: a part "
                                       "for mflm merge")
                           ->check(frame_range_form());
    cmd->add_option("--profile", st->profile, "write seconds per stage and counts to this JSON file");
    return {cmd, [st] {
                SolveJob job = solve_job_of(st->flags, st->scene, st->out);
                check_output_file(st->out);
                job.checkpoint_path = st->out + ".partial";
                job.leave_device_open = true;  // (main ends with std::_Exit)
                if (!st->profile.empty()) {
                    check_output_file(st->profile);
                    job.profile_path = st->profile;
                }
                report_solve(run_solve_job(job), st->out);
                return 0;
            }};
}

Command add_render_command(CLI::App& app) {
    struct State {
        std::string radani, dir, frames;
        int threads = 0;
        double fps = 0.0;
        RenderFlags flags;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("render", "render a .radani animation to frames or a movie");
    cmd->add_option("radani", st->radani, ".radani file")->required();
    cmd->add_option("-o", st->dir, "output directory")->required();
    add_render_flags(*cmd, st->flags);
    CLI::Option* frames = cmd->add_option("--frames", st->frames, "frames A-B or a single frame");
    cmd->add_option("--threads", st->threads, "render threads (0 = all this process may use)")->check(CLI::NonNegativeNumber);
    CLI::Option* fps = cmd->add_option("--fps", st->fps, "mp4: frames per second (default: the file's)")
                           ->check(positive_number());
    return {cmd, [st, frames, fps] {
                if (fps->count() > 0 && st->flags.format != "mp4")
                    throw UsageError("--fps is the movie's rate: it needs --format mp4 (images carry no rate)");
                RenderJob job = render_job_of(st->flags, st->dir, st->threads);  // its checks before the read
                const RadiosityAnimation r = read_radani(st->radani);
                if (fps->count() > 0) job.fps = float(st->fps);
                if (frames->count() > 0) {
                    const auto fr = frame_range_of(st->frames);
                    job.first_frame = fr.first;
                    job.last_frame = fr.second;
                }
                report_render(run_render_job(r, job), st->dir);
                return 0;
            }};
}

Command add_run_command(CLI::App& app, const std::string& argv0) {
    struct State {
        std::string scene, dir;
        SolveFlags solve;
        RenderFlags render;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("run", "solve and render in one go");
    cmd->add_option("scene", st->scene, "glTF 2.0 scene (default: data/cornell_box.gltf)");
    cmd->add_option("-o", st->dir, "output directory")->required();
    add_solve_flags(*cmd, st->solve);
    add_render_flags(*cmd, st->render);
    return {cmd, [st, argv0] {
                const std::string scene = st->scene.empty() ? default_scene_path(argv0) : st->scene;
                const RenderJob rjob = render_job_of(st->render, st->dir, st->solve.threads);
                const std::string out = (fs::path(st->dir) / (fs::path(scene).stem().string() + ".radani")).string();
                // solve first, so bad input leaves no output directory behind
                SolveJob job = solve_job_of(st->solve, scene, "");
                job.checkpoint_path = out + ".partial";
                job.leave_device_open = true;  // (main ends with std::_Exit)
                const SolveJobResult res = run_solve_job(job);
                make_output_dir(st->dir);
                write_radani(res.radani, out);
                std::error_code ec;
                fs::remove(job.checkpoint_path, ec);
                report_solve(res, out);
                report_render(run_render_job(res.radani, rjob), st->dir);
                if (st->render.format == "mp4") std::fprintf(stderr, "the movie is %s/animation.mp4\n", st->dir.c_str());
                else std::fprintf(stderr, "frames are in %s/frame_NNNN.%s\n", st->dir.c_str(), st->render.format.c_str());
                return 0;
            }};
}

Command add_study_command(CLI::App& app) {
    struct State {
        StudyOptions so;
        std::string lines_from = "bundles";
        std::vector<std::string> transfers{"multipath"};
    };
    auto st = std::make_shared<State>();
    StudyOptions* so = &st->so;
    CLI::App* cmd = app.add_subcommand("study", "run time against error over lines and frames");
    cmd->add_option("scene", so->scene_path, "glTF 2.0 scene")->required();
    cmd->add_option("-o", so->output_dir, "output directory (study.csv and PNG figures)")->required();
    cmd->add_option("--lines", so->lines, "line counts, e.g. 1e4,1e5,1e6")->delimiter(',')->transform(count_form());
    cmd->add_option("--scene", so->scene_choice, "the glTF scene to study, by index or name (default: the file's)");
    cmd->add_option("--frames-together", so->frames_together,
                    "how many frames one solve covers, e.g. 1,2,4,8,16,32,60 (the default, capped "
                    "at the scene's frames)")
        ->delimiter(',')
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--seeds", so->seeds, "repeats with seeds 1..N")->check(CLI::Range(1, 100000));
    cmd->add_option("--transfers", st->transfers, "transfer rules to compare: multipath, jacobi or multipath,jacobi")
        ->delimiter(',')
        ->check(name_of({"multipath", "jacobi"}));
    cmd->add_option("--reference", so->reference,
                    "auto (analytic when known, else a converged solve, cached) or a .radani");
    cmd->add_option("--patch-size", so->patch_size, "largest patch edge, in scene units")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd->add_option("--first-shot", so->first_shot, "first-shot rays as a fraction of --lines")
        ->check(finite_number())->check(CLI::Range(0.0, 100.0));
    cmd->add_option("--device", so->device, "OpenCL device");
    cmd->add_option("--fps", so->fps, "frames per second")->check(positive_number());
    cmd->add_option("--lines-from", st->lines_from,
                    "the sweep's lines: bundles (the default, as solve's) or sphere (a converged "
                    "reference always uses sphere lines)")
        ->check(name_of({"sphere", "bundles"}));
    cmd->add_option("--bundle-side", so->bundle_side,
                    "bundles: lines per side of each grid (0: cells about a patch wide)")
        ->check(bundle_side_form());
    return {cmd, [st] {
                st->so.lines_from = line_source_named(st->lines_from);
                st->so.transfers.clear();
                for (const auto& t : st->transfers) st->so.transfers.push_back(transfer_rule_named(t));
                const StudyResult res = run_study(st->so);
                char jump[32] = "n/a";
                if (res.group_jump >= 0.0) std::snprintf(jump, sizeof jump, "%.2g", res.group_jump);
                std::fprintf(stderr,
                             "study: %zu runs against the %s reference; error slope against lines "
                             "%.2f; jump at a group boundary %s; wrote %s/study.csv, summary.txt, "
                             "error_vs_lines.png, time_per_frame.png, error_vs_time.png\n",
                             res.rows.size(), res.reference_kind.c_str(), res.slope, jump,
                             st->so.output_dir.c_str());
                return 0;
            }};
}

Command add_stats_command(CLI::App& app) {
    struct State {
        std::string radani;
        bool json = false, patches = false;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("stats", "print the figures of a .radani file");
    cmd->add_option("radani", st->radani, ".radani file")->required();
    cmd->add_flag("--json", st->json, "print one JSON object")->required();
    cmd->add_flag("--patches", st->patches, "add every patch's radiosity");
    return {cmd, [st] {
                std::cout << stats_json(read_radani(st->radani), st->patches) << "\n";
                return 0;
            }};
}

Command add_merge_command(CLI::App& app) {
    struct State {
        MergeJob job;
        std::string frames;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("merge", "merge the parts of a solve (--frames, --chains) into one .radani");
    cmd->add_option("parts", st->job.parts, ".radani parts of one solve")->required();
    cmd->add_option("-o", st->job.output_path, "output .radani file")->required();
    CLI::Option* frames = cmd->add_option("--frames", st->frames,
                                          "the frames the parts must cover (default: the whole animation)")
                              ->check(frame_range_form());
    cmd->add_flag("--partial", st->job.partial, "write what is there and say what is missing");
    return {cmd, [st, frames] {
                check_output_file(st->job.output_path);
                if (frames->count() > 0) {
                    const auto fr = frame_range_of(st->frames);
                    st->job.first_frame = fr.first;
                    st->job.last_frame = fr.second;
                }
                const MergeResult res = run_merge_job(st->job);
                for (const auto& m : res.missing) std::fprintf(stderr, "merge: missing %s\n", m.c_str());
                std::fprintf(stderr, "merged %zu parts: %d frames (%d-%d), %llu chains, in %.2fs; wrote %s\n",
                             res.parts, res.frames, res.first_frame, res.last_frame,
                             static_cast<unsigned long long>(res.chains), res.seconds,
                             st->job.output_path.c_str());
                return 0;
            }};
}

namespace {

// The options of `cmd` [from, to) in declaration order, as they were given (validated,
// transformed), for a command line that passes them on; `skip` names left out.
std::vector<std::string> given_options(const CLI::App& cmd, std::size_t from, std::size_t to,
                                       const std::vector<std::string>& skip) {
    std::vector<std::string> out;
    const auto options = cmd.get_options();
    for (std::size_t i = from; i < std::min(to, options.size()); ++i) {
        const CLI::Option* o = options[i];
        if (o->count() == 0 || std::find(skip.begin(), skip.end(), o->get_name()) != skip.end()) continue;
        if (o->get_expected_min() == 0) {  // a flag
            out.push_back(o->get_name());
            continue;
        }
        for (const auto& v : o->results()) {
            out.push_back(o->get_name());
            out.push_back(v);
        }
    }
    return out;
}

std::string absolute_path(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

}  // namespace

Command add_submit_command(CLI::App& app) {
    struct State {
        std::string scene, out, by = "frames";
        SubmitJob job;
        SolveFlags flags;
        RenderFlags render;
        std::size_t solve_from = 0, solve_to = 0, render_from = 0, render_to = 0;
    };
    auto st = std::make_shared<State>();
    CLI::App* cmd = app.add_subcommand("submit", "solve on a Slurm cluster: a job array of parts, then their merge");
    cmd->add_option("scene", st->scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    cmd->add_option("-o", st->out, "output .radani file (the job's scripts go to OUT.radani.slurm/)")->required();
    cmd->add_option("--tasks", st->job.tasks, "tasks of the array, each solving one part")
        ->required()->check(CLI::Range(1, 100000));
    cmd->add_option("--by", st->by, "split the frames, or the chains (every frame in each task)")
        ->check(CLI::IsMember({"frames", "chains"}));
    st->solve_from = cmd->get_options().size();
    add_solve_flags(*cmd, st->flags);
    st->solve_to = cmd->get_options().size();
    cmd->add_option("--partition", st->job.partition, "Slurm partition of every job");
    cmd->add_option("--time", st->job.time, "Slurm time limit of every job (e.g. 2:00:00)");
    cmd->add_option("--sbatch", st->job.sbatch_args, "an argument for every sbatch, e.g. --sbatch=--mem=8G (repeatable)");
    cmd->add_option("--render", st->job.render_dir, "then render the merged animation into DIR (an array by frames)");
    st->render_from = cmd->get_options().size();
    add_render_flags(*cmd, st->render);
    st->render_to = cmd->get_options().size();
    cmd->add_flag("--dry-run", st->job.dry_run, "write the scripts and print the sbatch commands, submit nothing");
    cmd->add_flag("--wait", st->job.wait, "return when the merge (or render) has finished, with its exit code");
    return {cmd, [st, cmd] {
                SubmitJob& job = st->job;
                const SolveJob solve = solve_job_of(st->flags, st->scene, st->out);
                check_output_file(st->out);
                const Scene scene = load_gltf_scene(st->scene, nullptr, solve.scene_choice);
                const FrameRange frames = select_frames(scene, solve.first_frame, solve.last_frame, solve.fps);
                job.first_frame = frames.first;
                job.last_frame = frames.last;
                job.chains = chain_count(solve.solve);
                job.by_chains = st->by == "chains";
                std::error_code ec;
                const fs::path self = fs::canonical("/proc/self/exe", ec);
                job.mflm_path = ec ? absolute_path("mflm") : self.string();
                job.scene_path = absolute_path(st->scene);
                job.output_path = absolute_path(st->out);
                if (!job.render_dir.empty()) job.render_dir = absolute_path(job.render_dir);
                job.threads_given = st->flags.threads > 0;
                // every solve option as given goes on to the tasks (each sets its own part and
                // --resume), every render option to the render
                job.solve_args = given_options(*cmd, st->solve_from, st->solve_to, {"--frames", "--resume"});
                job.render_args = given_options(*cmd, st->render_from, st->render_to, {});
                job.render_movie = st->render.format == "mp4";
                if (!job.render_dir.empty()) render_job_of(st->render, job.render_dir, 0);  // its checks now, not after the solve
                const SubmitResult res = run_submit_job(job);
                std::fprintf(stderr, "submit: wrote %s/ (task.sh, merge.sh%s, README)\n", res.dir.c_str(),
                             job.render_dir.empty() ? "" : ", render.sh");
                if (job.dry_run) {
                    for (const auto& c : res.commands) std::printf("%s\n", c.c_str());
                    return 0;
                }
                std::fprintf(stderr, "submit: array job %s (%d tasks), merge job %s%s%s\n", res.array_id.c_str(),
                             job.tasks, res.merge_id.c_str(), res.render_id.empty() ? "" : ", render job ",
                             res.render_id.c_str());
                if (job.wait && res.exit_code != 0)
                    std::fprintf(stderr, "submit: the %s job ended %s%swith exit code %d (logs in %s/logs; the README says "
                                 "how to rerun a failed task)\n",
                                 res.failed_job.c_str(), res.final_state.c_str(),
                                 res.final_state.empty() ? "" : " ", res.exit_code, res.dir.c_str());
                return job.wait ? res.exit_code : 0;
            }};
}

Command add_devices_command(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("devices", "list the OpenCL devices");
    return {cmd, [] {
                for (const auto& line : ClContext::list_devices()) std::cout << line << "\n";
                return 0;
            }};
}

}  // namespace mflm::cli
