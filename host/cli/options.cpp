// options.cpp — the solve and render option groups, their validators, and the jobs they make.
#include "cli/options.h"

#include <cmath>
#include <cstdlib>
#include <functional>

#include "engine/line_plan.h"
#include "util/error.h"
#include "util/parse.h"

namespace mflm::cli {
namespace {

// A validator from a parser of util/parse.h: its UsageError becomes CLI11's message, which CLI11
// prefixes with the option's name.
CLI::Validator parsed_by(std::function<void(std::string&)> parse, const std::string& form) {
    return CLI::Validator(
        [parse = std::move(parse)](std::string& s) -> std::string {
            try {
                parse(s);
                return {};
            } catch (const UsageError& e) {
                return e.what();
            }
        },
        form);
}

CLI::Validator group_form() {
    return parsed_by(
        [](std::string& s) {
            if (s == "auto") return;
            if (parse_count(s, "") > 1000000) throw UsageError("'" + s + "' is too large");
        },
        "K|auto");
}

}  // namespace

CLI::Validator bundle_side_form() {
    return parsed_by(
        [](std::string& s) {
            const std::uint64_t v = s == "0" ? 0 : parse_count(s, "");
            if (v == 1 || v > 4096) throw UsageError("must be 0 or from 2 to 4096");
        },
        "0|2..4096");
}

CLI::Validator count_form() {
    return parsed_by([](std::string& s) { s = std::to_string(parse_count(s, "")); }, "COUNT");
}

CLI::Validator bytes_form() {
    return parsed_by([](std::string& s) { parse_bytes(s, ""); }, "BYTES");
}

CLI::Validator frame_range_form() {
    return parsed_by([](std::string& s) { parse_frame_range(s, ""); }, "A-B");
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return "'" + s + "' is not a finite number";
            return {};
        },
        "NUMBER");
}

CLI::Validator positive_number() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(s.c_str(), &end);
            if (end == s.c_str() || *end != '\0' || !std::isfinite(v) || !(v > 0.0))
                return "'" + s + "' is not a number above 0";
            return {};
        },
        "POSITIVE");
}

CLI::Validator size_form() {
    return parsed_by(
        [](std::string& s) {
            int w = 0, h = 0;
            parse_size(s, "", &w, &h);
        },
        "WxH");
}

CLI::Validator name_of(const std::vector<std::string>& names) { return CLI::IsMember(names); }

LineSource line_source_named(const std::string& name) {
    MFLM_CHECK(name == "sphere" || name == "bundles", name);
    return name == "bundles" ? LineSource::Bundles : LineSource::Sphere;
}

TransferRule transfer_rule_named(const std::string& name) {
    MFLM_CHECK(name == "multipath" || name == "jacobi", name);
    return name == "jacobi" ? TransferRule::Jacobi : TransferRule::MultiPath;
}

void add_solve_flags(CLI::App& cmd, SolveFlags& f) {
    cmd.add_option("--lines", f.lines, "global lines (200000, 2e5, 200k, 2M)")->transform(count_form());
    cmd.add_option("--scene", f.scene_choice, "the glTF scene to solve, by index or name (default: the file's)");
    cmd.add_option("--lines-from", f.lines_from,
                   "how the lines are made: bundles (the default: parallel lines on a grid, a "
                   "direction per bundle) or sphere (through two uniform points on the bounding "
                   "sphere)")
        ->check(name_of({"sphere", "bundles"}));
    cmd.add_option("--bundle-side", f.bundle_side,
                   "bundles: lines per side of each bundle's square grid (0, the default: cells "
                   "about a patch wide)")
        ->check(bundle_side_form());
    cmd.add_option("--seed", f.seed, "random seed");
    f.frames = cmd.add_option("--frames", f.frames_text, "frames A-B or a single frame");
    cmd.add_option("--fps", f.fps, "frames per second (frame f is at t = f / fps)")
        ->check(positive_number());
    cmd.add_option("--patch-size", f.patch_size, "largest patch edge, in scene units (0: from the scene's size)")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd.add_flag("--independent", f.independent,
                 "solve every frame on its own with the same lines (the baseline)");
    cmd.add_option("--device", f.device, "OpenCL device: cpu, gpu, P:D or a name part");
    cmd.add_option("--threads", f.threads,
                   "threads for the transfer, the renderer and PoCL's CPU device (0 = all this process may use; the "
                   "transfer then takes one per 24 frames solved together)")
        ->check(CLI::NonNegativeNumber);
    cmd.add_option("--first-shot", f.first_shot,
                   "rays shot from static emitters first, as a fraction of --lines (0 = none)")
        ->check(finite_number())->check(CLI::Range(0.0, 100.0));
    cmd.add_option("--group", f.group,
                   "solve the frames in groups of K frames (or auto: the knee of the cost per "
                   "frame), each with the same lines")
        ->check(group_form());
    cmd.add_option("--transfer", f.transfer,
                   "multipath (global multi-path, one pass) or jacobi (global transfer iterations "
                   "over the same lines)")
        ->check(name_of({"multipath", "jacobi"}));
    cmd.add_option("--error-batches", f.error_batches,
                   "independent chains of lines whose spread gives each patch's standard error "
                   "(1 = one chain, no estimate)")
        ->check(CLI::Range(1, 1024));
    cmd.add_option("--checkpoint-every", f.checkpoint_every,
                   "seconds between checkpoints (OUT.radani.partial; 0 = only when interrupted)")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd.add_flag("--resume", f.resume, "go on from the checkpoint of an interrupted solve with the same options");
    cmd.add_option("--memory-limit", f.memory_limit,
                   "memory the solve may use (24G, 500M, 8GiB; default 80% of physical memory, or "
                   "the cgroup's limit when lower): more frames than fit are solved in groups")
        ->check(bytes_form());
}

std::pair<int, int> frame_range_of(const std::string& text) { return parse_frame_range(text, "--frames"); }

SolveJob solve_job_of(const SolveFlags& f, const std::string& scene, const std::string& out) {
    SolveJob job;
    job.scene_path = scene;
    job.scene_choice = f.scene_choice;
    job.output_path = out;
    job.fps = f.fps;
    job.patch_size = f.patch_size;
    job.device = f.device;
    job.solve.lines = f.lines;
    job.solve.lines_from = line_source_named(f.lines_from);
    job.solve.bundle_side = f.bundle_side;
    job.solve.seed = f.seed;
    job.solve.independent = f.independent;
    job.solve.threads = f.threads;
    job.solve.first_shot = f.first_shot;
    job.solve.error_batches = f.error_batches;
    job.solve.transfer = transfer_rule_named(f.transfer);
    job.checkpoint_every = f.checkpoint_every;
    job.resume = f.resume;
    if (!f.memory_limit.empty()) job.memory_limit = parse_bytes(f.memory_limit, "--memory-limit");
    if (f.group == "auto") job.group_auto = true;
    else if (!f.group.empty()) job.solve.group = int(parse_count(f.group, "--group"));
    if (f.chains && f.chains->count() > 0) {
        const auto r = parse_frame_range(f.chains_text, "--chains");
        const std::uint64_t chains = chain_count(job.solve);
        if (std::uint64_t(r.second) >= chains)
            throw UsageError("--chains " + f.chains_text + ": " + std::to_string(f.lines) + " lines make " +
                             std::to_string(chains) + (chains == 1 ? " chain (0)" : " chains (0-" + std::to_string(chains - 1) + ")") +
                             ": at most --error-batches, each of at least 125k lines");
        job.solve.first_chain = std::uint64_t(r.first);
        job.solve.last_chain = std::uint64_t(r.second);
    }
    if (f.frames && f.frames->count() > 0) {
        const auto r = frame_range_of(f.frames_text);
        job.first_frame = r.first;
        job.last_frame = r.second;
    }
    return job;
}

void add_render_flags(CLI::App& cmd, RenderFlags& f) {
    cmd.add_option("--camera", f.camera, "glTF camera name (default: the first camera)");
    cmd.add_option("--size", f.size, "image size WxH (default 640 wide, camera aspect)")->check(size_form());
    cmd.add_option("--format", f.format,
                   "png (tone-mapped sRGB frames), exr (linear radiance frames) or mp4 (the "
                   "tone-mapped frames as one H.264 movie, DIR/animation.mp4)")
        ->check(CLI::IsMember({"png", "exr", "mp4"}));
    f.quality_option = cmd.add_option("--quality", f.quality,
                                      "mp4: x264's constant rate factor, 1 to 51 (default 18: visually "
                                      "lossless; +6 halves the size), or 0: lossless (High 4:4:4 "
                                      "Predictive, which browsers do not play)")
                           ->check(CLI::Range(0, 51));
    cmd.add_option("--exposure", f.exposure,
                   "multiplier on radiance before the tone map (default: one automatic exposure "
                   "for the whole sequence)")
        ->check(finite_number())->check(CLI::NonNegativeNumber);
    cmd.add_option("--supersampling", f.supersampling, "samples per pixel side (default 3)")
        ->check(CLI::Range(1, 8));
}

RenderJob render_job_of(const RenderFlags& f, const std::string& dir, int threads) {
    if (f.quality_option && f.quality_option->count() > 0 && f.format != "mp4")
        throw UsageError("--quality is the movie's: it needs --format mp4 (PNG is lossless, EXR holds floats)");
    RenderJob job;
    job.output_dir = dir;
    job.camera = f.camera;
    if (!f.size.empty()) parse_size(f.size, "--size", &job.width, &job.height);
    job.format = f.format;
    if (f.exposure > 0.0) job.exposure = static_cast<float>(f.exposure);
    job.supersampling = f.supersampling;
    job.quality = f.quality;
    job.threads = threads;
    return job;
}

}  // namespace mflm::cli
