// pocl_tidy.cpp — the stale empty temporaries of PoCL's kernel cache removed.
#include "cl/pocl_tidy.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "util/user_cache.h"

namespace mflm {

namespace fs = std::filesystem;

std::string pocl_cache_dir() {
    if (const char* d = std::getenv("POCL_CACHE_DIR"); d && *d) return d;
    return user_cache_dir("pocl/kcache");
}

bool is_pocl_temporary(const std::string& name) {
    // mkstemp's "tempfile_XXXXXX": six letters or digits, nothing after
    constexpr std::size_t kPrefix = 9, kRandom = 6;
    if (name.size() != kPrefix + kRandom || name.compare(0, kPrefix, "tempfile_") != 0) return false;
    return std::all_of(name.begin() + kPrefix, name.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; });
}

std::size_t tidy_pocl_cache(const std::string& dir, std::chrono::seconds max_age, std::chrono::seconds every) {
    if (dir.empty()) return 0;
    std::error_code ec;
    const fs::path marker = fs::path(dir) / ".mflm-tidied";
    const auto now = fs::file_time_type::clock::now();
    const auto last = fs::last_write_time(marker, ec);
    if (!ec && now - last < every) return 0;  // (one stat a run, most runs)
    if (!fs::is_directory(dir, ec)) return 0;
    {
        std::ofstream touch(marker, std::ios::app);
        if (!touch) return 0;  // not ours to write
    }
    fs::last_write_time(marker, now, ec);
    std::size_t removed = 0;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::directory_entry& e = *it;
        if (!is_pocl_temporary(e.path().filename().string())) continue;
        std::error_code fe;
        // (a link is no temporary of PoCL's: never followed)
        if (e.is_symlink(fe) || fe || !e.is_regular_file(fe) || e.file_size(fe) != 0 || fe) continue;
        const auto written = e.last_write_time(fe);
        if (fe || now - written < max_age) continue;  // (one being written now is young)
        if (fs::remove(e.path(), fe)) ++removed;
    }
    return removed;
}

}  // namespace mflm
