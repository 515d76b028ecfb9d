// main.cpp — the mflm command line: declares the commands, runs the one named, and maps errors
// to exit codes (0 success, 2 bad input, usage or environment, 128 + the signal when interrupted:
// 130 for Ctrl-C, 143 for SIGTERM, as a shell and Slurm read them; 1 anything else).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cl/cl_context.h"
#include "cli/commands.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/version.h"

namespace {

// CLI11 parses; help and version print and exit 0; a parse error is named with a pointer to help.
// Returns -1 when the command line parsed.
int parse(CLI::App& app, int argc, char** argv) {
    // a first word that is no command gets named (CLI11 would only say one is required)
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        for (const auto* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
        if (!known) {
            std::fprintf(stderr,
                         "mflm: unknown command '%s' (commands: solve, stats, render, run, study, "
                         "devices, merge, submit, export, view; see mflm --help)\n",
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
    return -1;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace mflm;
    CLI::App app{"mflm — radiosity animations with the Multi-Frame Lighting Method"};
    app.set_version_flag("--version", std::string(kMflmVersion));
    app.require_subcommand(1);
    const std::vector<cli::Command> commands{
        cli::add_solve_command(app), cli::add_stats_command(app),          cli::add_render_command(app),
        cli::add_run_command(app, argv[0]), cli::add_study_command(app), cli::add_devices_command(app),
        cli::add_merge_command(app), cli::add_submit_command(app),   cli::add_export_command(app),
        cli::add_view_command(app)};
    if (const int code = parse(app, argc, argv); code >= 0) return code;
    try {
        for (const auto& c : commands)
            if (c.app->parsed()) {
                const int code = c.run();
                // Every output is whole and in place (util/atomic_file.h): the process ends here,
                // its memory, PoCL's programs and LLVM's modules left to the system (their
                // destructors cost a small solve about 10 ms; the devices were left open).
                std::fflush(nullptr);
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
                std::_Exit(code);  // (a sanitizer's build returns: its checks run at the exit)
#endif
                return code;
            }
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 128 + (mflm::interrupt_signal() != 0 ? mflm::interrupt_signal() : SIGINT);
    } catch (const InputError& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 2;
    } catch (const EnvironmentError& e) {
        std::fprintf(stderr, "mflm: %s\n", e.what());
        return 2;
    } catch (const cl::Error& e) {
        std::fprintf(stderr, "mflm: OpenCL error %d in %s\n", e.err(), e.what());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "mflm: out of memory: the machine could not give what this command needed; "
                             "give a larger --patch-size, fewer --frames, or a lower --memory-limit for the solve's plan\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mflm: internal error: %s\n", e.what());
        return 1;
    }
    return 1;
}
