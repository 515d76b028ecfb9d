// merge_job.h — parts of one solve back into one animation (what `mflm merge` does): frame parts
// concatenated, chain parts pooled (their chains summed in chain order, so the merged file is the
// one-process solve's to the bit), any grid of both.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace mflm {

struct MergeJob {
    std::vector<std::string> parts;  // .radani files made by `mflm solve` (--frames, --chains)
    std::string output_path;
    // the frames the parts must cover (default: the whole animation the parts were meshed over)
    std::optional<int> first_frame, last_frame;
    bool partial = false;  // write what is there (one contiguous run of frames) and say what is missing
};

struct MergeResult {
    int frames = 0, first_frame = 0, last_frame = 0;
    std::size_t parts = 0;
    std::uint64_t chains = 1;      // chains behind the merged answers (fewest, --partial)
    std::vector<std::string> missing;  // what --partial left out, in words
    double seconds = 0.0;
};

// Throws InputError naming the part for parts of another scene or other options, overlaps and
// gaps (unless partial); nothing is written then.
MergeResult run_merge_job(const MergeJob& job);

}  // namespace mflm
