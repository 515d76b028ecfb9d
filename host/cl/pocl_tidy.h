// pocl_tidy.h — PoCL (3.1, Debian 12's) leaves an empty tempfile_XXXXXX in its kernel cache at
// every start, so a farm's thousands of short tasks fill the directory with them: the empty
// ones older than an hour are removed, at most once a day.
#pragma once
#include <chrono>
#include <cstddef>
#include <string>

namespace mflm {

// PoCL's kernel cache: $POCL_CACHE_DIR, else $XDG_CACHE_HOME/pocl/kcache, else
// $HOME/.cache/pocl/kcache; empty when there is none.
std::string pocl_cache_dir();

// Whether `name` is one of PoCL's temporaries: tempfile_ and six letters or digits (mkstemp's).
bool is_pocl_temporary(const std::string& name);

// Removes the empty regular files (not links) with PoCL's temporaries' names in `dir` last written more than `max_age` ago, unless
// its marker (.mflm-tidied, touched at every tidying) is younger than `every`. Returns how many
// were removed; a directory that cannot be read or written is left as it is without a word.
std::size_t tidy_pocl_cache(const std::string& dir, std::chrono::seconds max_age = std::chrono::hours(1),
                            std::chrono::seconds every = std::chrono::hours(24));

}  // namespace mflm
