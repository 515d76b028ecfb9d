// study.h — `mflm study`: run time against error over line counts, frames solved together and
// seeds, against an analytic, converged or given reference; a CSV row per run and PNG figures.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/solver.h"

namespace mflm {

struct StudyOptions {
    std::string scene_path;
    std::string scene_choice;  // the glTF scene (index or name); empty: the file's default
    std::string output_dir;
    std::vector<std::uint64_t> lines{10000, 100000, 1000000};
    // frames one solve covers; empty: 1, 2, 4, 8, 16, 32, 60 capped at the scene's frames (a
    // still scene: 1). Counts past the scene's end are solved as asked (its last pose held).
    std::vector<int> frames_together;
    int seeds = 1;  // at least 1
    std::string reference = "auto";  // auto | a .radani file
    std::optional<int> first_frame;  // the first frame of every run (default: the scene's first)
    float fps = 24.0f;
    float patch_size = 0.0f;
    double first_shot = 1.0;
    std::vector<TransferRule> transfers{TransferRule::MultiPath};  // compared side by side
    // the construction of the sweep's lines (a converged reference always uses the sphere's)
    LineSource lines_from = LineSource::Bundles;
    std::uint32_t bundle_side = SolveOptions{}.bundle_side;
    std::string device;
    bool quiet = false;
};

struct StudyRow {
    TransferRule rule = TransferRule::MultiPath;
    std::uint64_t lines = 0;
    int frames_together = 0;
    std::uint64_t seed = 0;
    double wall = 0, per_frame = 0, first_shot = 0, intersect = 0, merge = 0, transfer = 0;
    double peak_mib = 0, counters_mib = 0;
    double rms = 0, worst = 0, flicker = -1;  // over the run's frames (rms: root mean square)
};

struct StudyResult {
    std::vector<StudyRow> rows;
    std::string reference_kind;  // "analytic (furnace)", "converged N lines", "file PATH"
    double slope = 0.0;          // fitted log-log slope of error against lines
    // the largest change grouping makes: the most frames together solved again in two groups
    // with the same lines, max relative difference (the lighting jump at a group boundary)
    double group_jump = -1.0;
};

StudyResult run_study(const StudyOptions& opt);

}  // namespace mflm
