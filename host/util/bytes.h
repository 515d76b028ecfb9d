// bytes.h — a file's bytes, and their FNV-1a 64 hash (the checksum of our chunked files, the
// identity of a scene's content).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

std::uint64_t fnv1a(const unsigned char* p, std::size_t n, std::uint64_t h = 1469598103934665603ull);

// Reads a whole file; throws InputError naming it as `kind` when it cannot be opened.
std::vector<unsigned char> read_whole_file(const std::string& path, const std::string& kind);

}  // namespace mflm
