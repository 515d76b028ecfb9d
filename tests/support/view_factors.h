// view_factors.h — closed-form view factors for the analytic scenes (tests and data/ answers).
#pragma once
#include <cmath>

namespace mflm::testing {

constexpr double kPi = 3.14159265358979323846;

// View factor between parallel, directly opposed rectangles a x b at distance c.
inline double parallel_view_factor(double a, double b, double c) {
    double X = a / c, Y = b / c;
    double x1 = std::sqrt(1 + X * X), y1 = std::sqrt(1 + Y * Y);
    return 2.0 / (kPi * X * Y) *
           (std::log(x1 * y1 / std::sqrt(1 + X * X + Y * Y)) + X * y1 * std::atan(X / y1) +
            Y * x1 * std::atan(Y / x1) - X * std::atan(X) - Y * std::atan(Y));
}

// View factor from rectangle 1 (w x l) to rectangle 2 (h x l), perpendicular, sharing edge l.
inline double perpendicular_view_factor(double w, double h, double l) {
    double H = h / l, W = w / l, HW = H * H + W * W;
    double a = (1 + W * W) * (1 + H * H) / (1 + HW);
    double b = W * W * (1 + HW) / ((1 + W * W) * HW);
    double c = H * H * (1 + HW) / ((1 + H * H) * HW);
    return 1.0 / (kPi * W) *
           (W * std::atan(1 / W) + H * std::atan(1 / H) - std::sqrt(HW) * std::atan(1 / std::sqrt(HW)) +
            0.25 * std::log(a * std::pow(b, W * W) * std::pow(c, H * H)));
}

}  // namespace mflm::testing
