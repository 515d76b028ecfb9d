// error_measures.h — how far a solution is from a reference: area-weighted relative RMS over
// patches, the worst patch, and flicker (the frame-to-frame change of the error where the
// reference itself does not change).
#pragma once
#include <vector>

namespace mflm {

struct FrameError {
    double rms = 0.0;    // sqrt(sum A |B - R|^2 / sum A |R|^2), rgb summed
    double worst = 0.0;  // max over patches of |B - R| / |R| (patches with |R| above 1% of the mean)
};

// b and ref: [patch][rgb] of one frame; area: per patch.
FrameError frame_error(const float* b, const float* ref, const std::vector<float>& area);

// Flicker between two consecutive frames: the RMS (area-weighted, relative to the reference) of
// the change of the error, over the patches whose reference changes by less than 0.1%.
// Returns a negative value when no patch qualifies.
double flicker(const float* b0, const float* b1, const float* r0, const float* r1,
               const std::vector<float>& area);

// Least-squares slope of log(y) against log(x) (points with x, y > 0).
double log_log_slope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace mflm
