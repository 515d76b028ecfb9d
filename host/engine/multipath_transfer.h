// multipath_transfer.h — the global multi-path counters of every patch at every frame, laid out
// [patch][frame][rgb] so one send is a contiguous sweep over the frames.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "engine/visibility_list.h"

namespace mflm {

class MultipathCounters {
public:
    // exit: power a patch injects per crossing (3 per patch, constant over frames);
    // reflectance: 3 per patch.
    MultipathCounters(std::size_t patches, int frames, std::vector<float> exit,
                      std::vector<float> reflectance);

    // Applies one line's sends to frames [fa, fb): all sends are computed from the counters as
    // they were before the line, then delivered (DESIGN: transfer rule 2). `scratch` is the
    // caller's buffer, so threads working on disjoint frame ranges share nothing.
    void apply(const Send* sends, std::size_t n, int fa, int fb, std::vector<float>& scratch);

    // First shot: patch j receives power `phi` (before its reflectance) at frames [fa, fb).
    // The reflected part is accumulated, and becomes patch j's emission on the global lines:
    // `per_crossing` converts power into power per crossing (S / (2 N A_j)), so the global
    // lines start from the first-shot distribution instead of carrying it as one lump.
    void deposit(std::uint32_t j, int fa, int fb, glm::vec3 phi, float per_crossing);

    int frames() const { return frames_; }
    std::size_t patches() const { return patches_; }
    // accumulated (received, reflected) power of patch p at frame f, channel c
    float accumulated(std::size_t p, int f, int c) const {
        return acc_[(p * std::size_t(frames_) + std::size_t(f)) * 3 + std::size_t(c)];
    }
    float unshot(std::size_t p, int f, int c) const {
        return unshot_[(p * std::size_t(frames_) + std::size_t(f)) * 3 + std::size_t(c)];
    }
    std::size_t bytes() const {
        return (unshot_.size() + acc_.size() + shot_exit_.size()) * sizeof(float);
    }

private:
    std::size_t patches_;
    int frames_;
    std::vector<float> exit_, rho_;
    std::vector<float> unshot_, acc_;
    std::vector<float> shot_exit_;  // [patch][frame][rgb], first-shot exit; empty until used
};

}  // namespace mflm
