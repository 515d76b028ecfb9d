// solve_parts.h — a solve cut into parts (frame ranges, chain ranges; mflm merge, mflm submit):
// what every part must share (the options its answers depend on) and how a range is split.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/solver.h"

namespace mflm {

// A fingerprint of every input the answers depend on but which frames and which chains are
// solved (and how many frames together): parts of one solve have the same.
std::uint64_t answer_fingerprint(std::uint64_t scene_hash, float fps, float patch_size, std::size_t patches,
                                 const SolveOptions& opt);
// The same options, readable ("lines 1000000, seed 1, ..."), for merge's messages.
std::string describe_answer_options(float fps, float patch_size, std::size_t patches, const SolveOptions& opt);

// [first, last] (inclusive) cut into at most n contiguous blocks as equal as can be, in order.
struct Block {
    std::uint64_t first = 0, last = 0;
};
std::vector<Block> split_evenly(std::uint64_t first, std::uint64_t last, std::uint64_t n);

}  // namespace mflm
