// program_cache.h — built OpenCL programs kept on disk as the device's binaries, by source,
// options and device, so a later process skips the OpenCL compiler (PoCL runs clang's front end
// on every source build, its own cache notwithstanding: a fixed cost of every solve).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "cl/cl_context.h"

namespace mflm {

// Where the binaries are kept: $MFLM_KERNEL_CACHE when set ("" or "off": nowhere), else
// $XDG_CACHE_HOME/mflm/kernels, else $HOME/.cache/mflm/kernels; empty when there is none.
std::string program_cache_dir();

// The file a program's binary is kept in: its label, then a hash of the source, the options and
// the device (its name, version, driver and platform), so any change builds anew.
std::string program_cache_path(const std::string& dir, const std::string& label, const cl::Device& device,
                               const std::string& source, const std::string& options);

// The binary kept at `path`, if any (unreadable counts as none: a cache).
std::optional<std::vector<unsigned char>> read_cached_program(const std::string& path);

// Keeps `program`'s binary for the device at `path` (whole or not at all); a cache that cannot be
// written is skipped without a word.
void keep_program(const std::string& path, const cl::Program& program);

}  // namespace mflm
