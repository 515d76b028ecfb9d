// atomic_file.h — an output file appears whole or not at all: written to a temporary beside it
// (a name no other writer uses, keeping the target's extension for writers that choose the
// format by it), synced to disk, then renamed over the target; on failure the temporary is gone.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace mflm {

// Calls write(tmp) to fill the temporary (the callee opens and closes it; it throws, or returns
// false with `why` set, when it cannot), then syncs and renames it over `path`. Failures are
// EnvironmentErrors naming `path` and `what` ("the image", "the profile").
void write_atomically(const std::string& path, const std::string& what,
                      const std::function<bool(const std::string& tmp, std::string* why)>& write);

void write_file_atomically(const std::string& path, const std::vector<unsigned char>& bytes);
void write_text_atomically(const std::string& path, const std::string& what, const std::string& text);

}  // namespace mflm
