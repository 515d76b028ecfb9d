// commands.h — the subcommands of mflm: each declares its options on the app and returns what
// runs once they are parsed (the exit code; errors are thrown and mapped in main).
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace mflm::cli {

struct Command {
    CLI::App* app;             // the subcommand, parsed() when the user named it
    std::function<int()> run;  // what it does
};

Command add_solve_command(CLI::App& app);
Command add_render_command(CLI::App& app);
// `run` solves and renders; without a scene, the default scene beside the program (argv0).
Command add_run_command(CLI::App& app, const std::string& argv0);
Command add_study_command(CLI::App& app);
Command add_stats_command(CLI::App& app);
Command add_merge_command(CLI::App& app);
Command add_submit_command(CLI::App& app);
Command add_devices_command(CLI::App& app);
// share_commands.cpp
Command add_export_command(CLI::App& app);
Command add_view_command(CLI::App& app);

}  // namespace mflm::cli
