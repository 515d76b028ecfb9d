// options.h — the command line's shared option groups (solve, render), declared once with CLI11
// validators and transformers (so `--help` documents every value a flag takes), and the jobs they
// make. Every check of user input that needs only the command line lives here.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/render_job.h"
#include "pipeline/solve_job.h"

namespace mflm::cli {

// Validators of the command line's value forms (util/parse.h), by name in --help.
CLI::Validator count_form();        // 200000, 2e5, 200k, 2M -> the whole number
CLI::Validator frame_range_form();  // A-B or A
CLI::Validator bytes_form();        // 24G, 500M, 8GiB
CLI::Validator size_form();         // WxH
CLI::Validator bundle_side_form();  // 0 (cells about a patch wide) or 2..4096 lines a side
CLI::Validator finite_number();     // a number, not inf or nan (CLI11's ranges let nan through)
CLI::Validator positive_number();   // a finite number above 0

// --lines-from's and --transfer's names, checked by name_of (a value in --help's {set}).
CLI::Validator name_of(const std::vector<std::string>& names);
LineSource line_source_named(const std::string& name);      // sphere | bundles
TransferRule transfer_rule_named(const std::string& name);  // multipath | jacobi

// The options of `mflm solve` that `run` shares (all but the scene, -o and --profile).
struct SolveFlags {
    std::uint64_t lines = 1000000;
    std::string scene_choice;
    std::string lines_from = "bundles";
    std::uint32_t bundle_side = SolveOptions{}.bundle_side;
    std::uint64_t seed = 1;
    CLI::Option* frames = nullptr;  // given at all (an empty range is an error)
    std::string frames_text;
    float fps = 24.0f, patch_size = 0.0f;
    bool independent = false;
    std::string device;
    int threads = 0;
    double first_shot = SolveOptions{}.first_shot;
    std::string group;  // K or auto
    std::string transfer = "multipath";
    int error_batches = SolveOptions{}.error_batches;
    double checkpoint_every = 60.0;
    bool resume = false;
    std::string memory_limit;  // empty: the default (default_memory_limit_bytes)
    CLI::Option* chains = nullptr;  // solve's --chains I-J (a chain part), when declared
    std::string chains_text;
};
void add_solve_flags(CLI::App& cmd, SolveFlags& f);
// The job of a solve of `scene` into `out` (empty: not written); sets PoCL's thread count.
SolveJob solve_job_of(const SolveFlags& f, const std::string& scene, const std::string& out);

// The options of `mflm render` that `run` shares (all but the file, -o, --frames, --threads).
struct RenderFlags {
    std::string camera, size;
    std::string format = "png";
    double exposure = 0.0;  // 0: automatic
    int supersampling = 3;
    int quality = RenderJob{}.quality;
    CLI::Option* quality_option = nullptr;  // given at all (it needs --format mp4)
};
void add_render_flags(CLI::App& cmd, RenderFlags& f);
RenderJob render_job_of(const RenderFlags& f, const std::string& dir, int threads);

// A frame range given as A-B or A (checked by frame_range_form).
std::pair<int, int> frame_range_of(const std::string& text);

}  // namespace mflm::cli
