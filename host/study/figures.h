// figures.h — the study's three charts: error against lines, time per frame against frames
// solved together, and error against time per frame (means over seeds).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "study/study.h"

namespace mflm {

// Writes error_vs_lines.png, time_per_frame.png and error_vs_time.png into dir, for the first of
// `transfers` (the others join the error-against-time chart at the most frames together).
// Returns the fitted log-log slope of error against lines at the most frames together.
double write_study_figures(const StudyResult& result, const std::vector<TransferRule>& transfers,
                           const std::vector<std::uint64_t>& lines, const std::vector<int>& together,
                           const std::string& scene_name, const std::string& dir);

}  // namespace mflm
