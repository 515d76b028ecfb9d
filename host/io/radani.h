// radani.h — the .radani file (docs/radani.md): a radiosity animation (animation/
// radiosity_animation.h) written atomically, read with every size and checksum verified.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "animation/radiosity_animation.h"

namespace mflm {

// 2: frames may share a solution (FSOL; a file without that table was written as version 1);
// 3: the END! checksum a word at a time (WordHash; 1 and 2 still read, byte by byte)
constexpr std::uint32_t kRadaniVersion = 3;
// Writes `path` atomically (a temporary file beside it, then rename). Throws EnvironmentError
// when it cannot be written.
void write_radani(const RadiosityAnimation& r, const std::string& path);

// Reads and verifies `path`; throws InputError for a missing, truncated, corrupt or newer file.
RadiosityAnimation read_radani(const std::string& path);
// The same from the file's bytes; `path` names it in messages.
RadiosityAnimation read_radani_from_memory(const std::vector<unsigned char>& bytes, const std::string& path);

}  // namespace mflm
