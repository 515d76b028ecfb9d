// parse.h — parsing of the command line's value forms: line counts, lists of them, frame
// ranges and image sizes.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mflm {

// "200000", "2e5", "200k", "2M", "1.5G" → a count; throws UsageError naming `option`.
std::uint64_t parse_count(const std::string& text, const std::string& option);

// A size in bytes, from 1M: 24G, 500M, 1.5GB, 8GiB, 2000000 (K M G T are powers of 1000, Ki Mi Gi
// Ti of 1024; a trailing B is allowed). Throws UsageError naming `option`.
std::uint64_t parse_bytes(const std::string& text, const std::string& option);

// "1e4,1e5,1M" → counts; throws UsageError naming `option`.
std::vector<std::uint64_t> parse_count_list(const std::string& text, const std::string& option);

// "1,2,4" → whole numbers from 1 to 100000; throws UsageError.
std::vector<int> parse_int_list(const std::string& text, const std::string& option);

// "A-B" or "A" → inclusive range; throws UsageError.
std::pair<int, int> parse_frame_range(const std::string& text, const std::string& option);

// "640x480" → width, height (1 to 16384 each); throws UsageError.
void parse_size(const std::string& text, const std::string& option, int* width, int* height);

// Messages name `option` first; with an empty one they begin at the quoted text.

}  // namespace mflm
