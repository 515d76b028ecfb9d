// user_cache.h — where a user's caches go (the XDG base directories' rule).
#pragma once
#include <cstdlib>
#include <string>

namespace mflm {

// $XDG_CACHE_HOME/<sub>, else $HOME/.cache/<sub>; empty when neither is set.
inline std::string user_cache_dir(const std::string& sub) {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/" + sub;
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/" + sub;
    return {};
}

}  // namespace mflm
