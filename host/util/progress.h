// progress.h — progress of a long stage on stderr: a bar with time left on a terminal, plain
// lines every 10% otherwise.
#pragma once
#include <chrono>
#include <string>

namespace mflm {

class Progress {
public:
    explicit Progress(std::string label);
    void update(double fraction);  // 0..1
    void finish();
    // ends the bar where it stands (a stage that stopped early)
    void stop();

private:
    std::string label_;
    std::chrono::steady_clock::time_point start_;
    bool tty_;
    int last_decile_ = -1;
    double last_draw_ = -1.0;
    bool done_ = false;
};

}  // namespace mflm
