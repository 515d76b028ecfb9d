// checkpoint.h — a solve's state saved at a boundary (OUT.radani.partial), so a killed or
// interrupted solve goes on to the very result an uninterrupted one gives.
#pragma once
#include <cstdint>
#include <string>

#include "engine/solver.h"

namespace mflm {

struct Checkpoint {
    // what the state belongs to: the scene and every option that shapes the answer
    std::uint64_t fingerprint = 0;
    int group = 0;  // frames solved together per pass, as chosen (so --group auto resumes alike)
    SolverCheckpoint state;
};

// A fingerprint of the inputs a solve's numbers depend on.
std::uint64_t solve_fingerprint(std::uint64_t scene_hash, const FrameRange& frames,
                                float patch_size, std::size_t patches, const SolveOptions& opt,
                                int group);

// Written atomically (the old checkpoint stays whole until the new one is in place).
void write_checkpoint(const Checkpoint& c, const std::string& path);
// Throws InputError for a file that is not a whole checkpoint of this version.
Checkpoint read_checkpoint(const std::string& path);

}  // namespace mflm
