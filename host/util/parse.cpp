// parse.cpp — value forms of the command line.
#include "util/parse.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "util/error.h"

namespace mflm {
namespace {

// "OPTION 'TEXT'" or, without an option (a CLI11 validator, which names it), "'TEXT'".
std::string quoted(const std::string& option, const std::string& text) {
    return (option.empty() ? "" : option + " ") + "'" + text + "'";
}

}  // namespace

std::uint64_t parse_count(const std::string& text, const std::string& option) {
    auto bad = [&]() {
        return UsageError(quoted(option, text) + " is not a count (e.g. 200000, 2e5, 200k, 2M)");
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
        throw UsageError(quoted(option, text) + " must be a whole number from 1 to 1e15");
    return static_cast<std::uint64_t>(v);
}

std::uint64_t parse_bytes(const std::string& text, const std::string& option) {
    const UsageError bad(quoted(option, text) + " is not a size in bytes (e.g. 24G, 500M, 8GiB)");
    std::string num = text;
    if (!num.empty() && (num.back() == 'B' || num.back() == 'b')) num.pop_back();
    double base = 1000.0;
    if (!num.empty() && num.back() == 'i') {
        base = 1024.0;
        num.pop_back();
    }
    double mult = 1.0;
    if (!num.empty()) {
        const std::string units = "KMGT";
        const std::size_t u = units.find(char(std::toupper(static_cast<unsigned char>(num.back()))));
        if (u != std::string::npos) {
            mult = std::pow(base, double(u + 1));
            num.pop_back();
        } else if (base == 1024.0) {
            throw bad;
        }
    }
    if (num.empty() || num.find_first_not_of("0123456789.") != std::string::npos) throw bad;
    char* end = nullptr;
    const double v = std::strtod(num.c_str(), &end) * mult;
    if (end != num.c_str() + num.size() || !std::isfinite(v)) throw bad;
    if (v < 1e6 || v > 1e18) throw UsageError(quoted(option, text) + " must be from 1M to 1000000T bytes");
    return static_cast<std::uint64_t>(v);
}

std::vector<std::uint64_t> parse_count_list(const std::string& text, const std::string& option) {
    std::vector<std::uint64_t> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(parse_count(item, option));
    if (out.empty()) throw UsageError(option + " needs at least one value");
    return out;
}

std::vector<int> parse_int_list(const std::string& text, const std::string& option) {
    std::vector<int> out;
    for (std::uint64_t v : parse_count_list(text, option)) {
        if (v > 100000) throw UsageError(quoted(option, std::to_string(v)) + " is too large");
        out.push_back(int(v));
    }
    return out;
}

std::pair<int, int> parse_frame_range(const std::string& text, const std::string& option) {
    auto bad = [&]() {
        return UsageError(quoted(option, text) + " is not a frame or range (e.g. 12 or 0-47)");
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
    if (b < a) throw UsageError(quoted(option, text) + " is reversed (the first frame is after the last)");
    return {a, b};
}

}  // namespace mflm

namespace mflm {

void parse_size(const std::string& text, const std::string& option, int* width, int* height) {
    const auto bad = [&]() { return UsageError(quoted(option, text) + " is not WIDTHxHEIGHT (e.g. 640x480)"); };
    const auto whole = [&](const std::string& s) {
        if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos) throw bad();
        return std::atoi(s.c_str());
    };
    const auto x = text.find('x');
    if (x == std::string::npos) throw bad();
    *width = whole(text.substr(0, x));
    *height = whole(text.substr(x + 1));
    if (*width < 1 || *height < 1 || *width > 16384 || *height > 16384)
        throw UsageError(quoted(option, text) + ": each side must be from 1 to 16384 pixels");
}

}  // namespace mflm
