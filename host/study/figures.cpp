// figures.cpp — the study's charts, from the rows of the sweep.
#include "study/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "study/error_measures.h"
#include "study/plot.h"

namespace mflm {
namespace {

const float kPalette[6][3] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.4f, 0.85f}, {0.1f, 0.6f, 0.2f},
                              {0.6f, 0.3f, 0.7f},   {0.9f, 0.6f, 0.1f},  {0.3f, 0.3f, 0.3f}};

void paint(PlotSeries& s, int colour) { std::copy(kPalette[colour % 6], kPalette[colour % 6] + 3, s.rgb); }

// The rows of one point of the sweep (one transfer rule, frames together, line count), over seeds.
struct Points {
    const std::vector<StudyRow>& rows;
    double mean(TransferRule rule, int k, std::uint64_t lines, double StudyRow::*field) const {
        double s = 0;
        int n = 0;
        for (const auto& r : rows)
            if (r.frames_together == k && r.lines == lines && r.rule == rule) {
                s += r.*field;
                ++n;
            }
        return n ? s / n : 0.0;
    }
    double rms(TransferRule rule, int k, std::uint64_t lines) const {  // root mean square over seeds
        double s = 0;
        int n = 0;
        for (const auto& r : rows)
            if (r.frames_together == k && r.lines == lines && r.rule == rule && r.rms >= 0) {
                s += r.rms * r.rms;
                ++n;
            }
        return n ? std::sqrt(s / n) : 0.0;
    }
    // Error (over seeds) of one rule and frames together at every line count, against the time
    // per frame, or against the lines when by_lines.
    PlotSeries error_series(TransferRule rule, int k, const std::vector<std::uint64_t>& lines, bool by_lines) const {
        PlotSeries s;
        for (auto l : lines) {
            s.x.push_back(by_lines ? double(l) : mean(rule, k, l, &StudyRow::per_frame));
            s.y.push_back(this->rms(rule, k, l));
        }
        return s;
    }
};

// A chart with a logarithmic x axis (and y axis when log_y).
Plot chart(const std::string& title, const std::string& x_label, const std::string& y_label, bool log_y) {
    Plot p;
    p.title = title;
    p.x_label = x_label;
    p.y_label = y_label;
    p.log_x = true;
    p.log_y = log_y;
    return p;
}

std::string frames_name(int k) { return std::to_string(k) + (k == 1 ? " frame" : " frames"); }

}  // namespace

double write_study_figures(const StudyResult& result, const std::vector<TransferRule>& transfers,
                           const std::vector<std::uint64_t>& lines, const std::vector<int>& together,
                           const std::string& scene_name, const std::string& dir) {
    namespace fs = std::filesystem;
    const Points pts{result.rows};
    const TransferRule rule = transfers.front();
    const int kmax = *std::max_element(together.begin(), together.end());
    const int kmin = *std::min_element(together.begin(), together.end());
    std::vector<int> ends{kmin};  // the fewest and the most frames solved together
    if (kmax != kmin) ends.push_back(kmax);
    double slope = 0.0;
    {
        Plot p = chart(scene_name + ": error against lines", "lines", "relative RMS error", true);
        for (std::size_t i = 0; i < ends.size(); ++i) {
            PlotSeries s = pts.error_series(rule, ends[i], lines, true);
            const double fit = log_log_slope(s.x, s.y);
            if (ends[i] == kmax) slope = fit;
            char name[64];
            std::snprintf(name, sizeof name, "%s, slope %.2f", frames_name(ends[i]).c_str(), fit);
            s.name = name;
            paint(s, int(i));
            p.series.push_back(s);
        }
        write_plot_png(p, (fs::path(dir) / "error_vs_lines.png").string());
    }
    {
        Plot p = chart(scene_name + ": time per frame against frames solved together", "frames solved together", "seconds per frame", false);
        for (std::size_t i = 0; i < lines.size(); ++i) {
            PlotSeries s;
            for (int k : together) {
                s.x.push_back(k);
                s.y.push_back(pts.mean(rule, k, lines[i], &StudyRow::per_frame));
            }
            s.name = std::to_string(lines[i]) + " lines";
            paint(s, int(i));
            p.series.push_back(s);
        }
        write_plot_png(p, (fs::path(dir) / "time_per_frame.png").string());
    }
    {
        Plot p = chart(scene_name + ": error against time per frame", "seconds per frame", "relative RMS error", true);
        for (std::size_t i = 0; i < ends.size(); ++i) {
            PlotSeries s = pts.error_series(rule, ends[i], lines, false);
            s.name = (ends[i] == 1 ? std::string("independent") : frames_name(ends[i]) + " together") +
                     (transfers.size() > 1 ? std::string(", ") + transfer_rule_name(rule) : "");
            paint(s, int(i));
            p.series.push_back(s);
        }
        // the other transfer rules at the most frames together: the equal-time comparison
        for (std::size_t t = 1; t < transfers.size(); ++t) {
            PlotSeries s = pts.error_series(transfers[t], kmax, lines, false);
            s.name = frames_name(kmax) + " together, " + transfer_rule_name(transfers[t]);
            paint(s, 2);
            p.series.push_back(s);
        }
        write_plot_png(p, (fs::path(dir) / "error_vs_time.png").string());
    }
    return slope;
}

}  // namespace mflm
