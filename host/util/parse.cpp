// parse.cpp — value forms of the command line.
#include "util/parse.h"

#include <cmath>
#include <cstdlib>

#include "util/error.h"

namespace mflm {

std::uint64_t parse_count(const std::string& text, const std::string& option) {
    auto bad = [&]() {
        return UsageError(option + " '" + text + "' is not a count (e.g. 200000, 2e5, 200k, 2M)");
    };
    if (text.empty()) throw bad();
    std::string num = text;
    double mult = 1.0;
    switch (num.back()) {
        case 'k': case 'K': mult = 1e3; num.pop_back(); break;
        case 'm': case 'M': mult = 1e6; num.pop_back(); break;
        case 'g': case 'G': mult = 1e9; num.pop_back(); break;
        default: break;
    }
    if (num.empty() || num.find_first_not_of("0123456789.eE+") != std::string::npos) throw bad();
    char* end = nullptr;
    double v = std::strtod(num.c_str(), &end);
    if (end != num.c_str() + num.size() || !std::isfinite(v)) throw bad();
    v *= mult;
    if (v < 1.0 || v > 1e15 || std::floor(v) != v)
        throw UsageError(option + " '" + text + "' must be a whole number from 1 to 1e15");
    return static_cast<std::uint64_t>(v);
}

std::pair<int, int> parse_frame_range(const std::string& text, const std::string& option) {
    auto bad = [&]() {
        return UsageError(option + " '" + text + "' is not a frame or range (e.g. 12 or 0-47)");
    };
    auto whole = [&](const std::string& s) {
        if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
            throw bad();
        return std::atoi(s.c_str());
    };
    auto dash = text.find('-');
    if (dash == std::string::npos) {
        int f = whole(text);
        return {f, f};
    }
    int a = whole(text.substr(0, dash)), b = whole(text.substr(dash + 1));
    if (b < a) throw UsageError(option + " '" + text + "' is reversed (the first frame is after the last)");
    return {a, b};
}

}  // namespace mflm
