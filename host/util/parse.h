// parse.h — parsing of the command line's value forms: line counts and frame ranges.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace mflm {

// "200000", "2e5", "200k", "2M", "1.5G" → a count; throws UsageError naming `option`.
std::uint64_t parse_count(const std::string& text, const std::string& option);

// "A-B" or "A" → inclusive range; throws UsageError.
std::pair<int, int> parse_frame_range(const std::string& text, const std::string& option);

}  // namespace mflm
