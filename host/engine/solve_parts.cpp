// solve_parts.cpp — the answer's fingerprint and description, and even blocks of a range.
#include "engine/solve_parts.h"

#include <sstream>

#include "util/bytes.h"
#include "util/error.h"
#include "util/version.h"

namespace mflm {

std::uint64_t answer_fingerprint(std::uint64_t scene_hash, float fps, float patch_size, std::size_t patches,
                                 const SolveOptions& opt) {
    std::uint64_t h = 1469598103934665603ull;
    const std::string version = kMflmVersion;
    h = fnv1a(reinterpret_cast<const unsigned char*>(version.data()), version.size(), h);
    fnv1a_mix(h, scene_hash);
    fnv1a_mix(h, fps);
    fnv1a_mix(h, patch_size);
    fnv1a_mix(h, static_cast<std::uint64_t>(patches));
    fnv1a_mix(h, opt.lines);
    fnv1a_mix(h, opt.seed);
    fnv1a_mix(h, static_cast<std::uint32_t>(opt.independent));
    fnv1a_mix(h, opt.first_shot);
    fnv1a_mix(h, opt.error_batches);
    fnv1a_mix(h, opt.flush);
    fnv1a_mix(h, static_cast<std::uint32_t>(opt.transfer));
    fnv1a_mix(h, opt.max_iterations);
    fnv1a_mix(h, static_cast<std::uint32_t>(opt.lines_from));
    if (opt.lines_from == LineSource::Bundles) fnv1a_mix(h, opt.bundle_side);
    return h;
}

std::string describe_answer_options(float fps, float patch_size, std::size_t patches, const SolveOptions& opt) {
    std::ostringstream o;
    o << "mflm " << kMflmVersion << ", lines " << opt.lines << ", seed " << opt.seed << ", fps " << fps
      << ", patch size " << patch_size << " (" << patches << " patches), first shot " << opt.first_shot
      << ", error batches " << opt.error_batches << ", flush " << opt.flush << ", transfer "
      << transfer_rule_name(opt.transfer);
    if (opt.transfer == TransferRule::Jacobi) o << " (at most " << opt.max_iterations << " iterations)";
    if (opt.independent) o << ", independent";
    if (opt.lines_from == LineSource::Bundles) o << ", bundles of side " << opt.bundle_side;
    return o.str();
}

std::vector<Block> split_evenly(std::uint64_t first, std::uint64_t last, std::uint64_t n) {
    MFLM_CHECK(last >= first && n >= 1, first << "-" << last << " in " << n);
    const std::uint64_t count = last - first + 1, blocks = std::min(n, count);
    std::vector<Block> out;
    std::uint64_t at = first;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t size = count / blocks + (b < count % blocks ? 1 : 0);
        out.push_back({at, at + size - 1});
        at += size;
    }
    return out;
}

}  // namespace mflm
