// clock.h — seconds elapsed on the steady clock, for stage times.
#pragma once
#include <chrono>

namespace mflm {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace mflm
