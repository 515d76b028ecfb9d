// test_pocl_tidy.cpp — PoCL's stale empty temporaries are removed from its cache, and nothing else:
// not a young one (being written), not one with bytes, not another name, not a link; at most once
// a day; the cache found where PoCL keeps it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "cl/pocl_tidy.h"

using namespace mflm;
namespace fs = std::filesystem;

namespace {

void make_file(const fs::path& p, const std::string& bytes, std::chrono::minutes age) {
    std::ofstream(p) << bytes;
    fs::last_write_time(p, fs::file_time_type::clock::now() - age);
}

fs::path fresh_dir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("mflm_pocl_tidy_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

}  // namespace

TEST(PoclTidy, RemovesTheStaleEmptyTemporariesOnly) {
    const fs::path d = fresh_dir("only");
    make_file(d / "tempfile_old001", "", std::chrono::minutes(120));
    make_file(d / "tempfile_Old002", "", std::chrono::minutes(61));
    make_file(d / "tempfile_young1", "", std::chrono::minutes(5));
    make_file(d / "tempfile_full01", "kernel bytes", std::chrono::minutes(120));
    make_file(d / "tempfile_notpocl.txt", "", std::chrono::minutes(120));  // not mkstemp's name
    make_file(d / "program.so", "", std::chrono::minutes(120));
    make_file(d / "target", "", std::chrono::minutes(120));
    fs::create_symlink(d / "target", d / "tempfile_link01");
    fs::create_directories(d / "tempfile_dir001");
    EXPECT_EQ(tidy_pocl_cache(d.string()), 2u);
    EXPECT_FALSE(fs::exists(d / "tempfile_old001"));
    EXPECT_FALSE(fs::exists(d / "tempfile_Old002"));
    for (const char* kept : {"tempfile_young1", "tempfile_full01", "tempfile_notpocl.txt", "program.so", "target",
                             "tempfile_link01", "tempfile_dir001"})
        EXPECT_TRUE(fs::exists(fs::symlink_status(d / kept))) << kept;
    fs::remove_all(d);
}

TEST(PoclTidy, KnowsPoclsTemporariesByName) {
    EXPECT_TRUE(is_pocl_temporary("tempfile_00AEDQ"));
    EXPECT_TRUE(is_pocl_temporary("tempfile_b5FIz9"));
    EXPECT_FALSE(is_pocl_temporary("tempfile_00AEDQ.cl"));
    EXPECT_FALSE(is_pocl_temporary("tempfile_00AED"));
    EXPECT_FALSE(is_pocl_temporary("tempfile_00-EDQ"));
    EXPECT_FALSE(is_pocl_temporary("atempfile_0AEDQ"));
}

TEST(PoclTidy, FindsPoclsCacheAsPoclDoes) {
    const char* keys[] = {"POCL_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
    std::string saved[3];
    bool had[3];
    for (int i = 0; i < 3; ++i) {
        const char* v = std::getenv(keys[i]);
        had[i] = v != nullptr;
        saved[i] = v ? v : "";
    }
    setenv("POCL_CACHE_DIR", "/p", 1);
    setenv("XDG_CACHE_HOME", "/x", 1);
    setenv("HOME", "/h", 1);
    EXPECT_EQ(pocl_cache_dir(), "/p");
    unsetenv("POCL_CACHE_DIR");
    EXPECT_EQ(pocl_cache_dir(), "/x/pocl/kcache");
    unsetenv("XDG_CACHE_HOME");
    EXPECT_EQ(pocl_cache_dir(), "/h/.cache/pocl/kcache");
    unsetenv("HOME");
    EXPECT_EQ(pocl_cache_dir(), "");
    for (int i = 0; i < 3; ++i) {
        if (had[i]) setenv(keys[i], saved[i].c_str(), 1);
        else unsetenv(keys[i]);
    }
}

TEST(PoclTidy, TidiesAtMostOnceADay) {
    const fs::path d = fresh_dir("daily");
    make_file(d / "tempfile_aaaaaa", "", std::chrono::minutes(120));
    EXPECT_EQ(tidy_pocl_cache(d.string()), 1u);
    make_file(d / "tempfile_bbbbbb", "", std::chrono::minutes(120));
    EXPECT_EQ(tidy_pocl_cache(d.string()), 0u) << "tidied again within the day";
    EXPECT_TRUE(fs::exists(d / "tempfile_bbbbbb"));
    // the marker a day old: tidied again
    fs::last_write_time(d / ".mflm-tidied", fs::file_time_type::clock::now() - std::chrono::hours(25));
    EXPECT_EQ(tidy_pocl_cache(d.string()), 1u);
    fs::remove_all(d);
}

TEST(PoclTidy, AMissingDirectoryIsLeftAlone) {
    const fs::path d = fs::temp_directory_path() / ("mflm_pocl_tidy_none_" + std::to_string(getpid()));
    fs::remove_all(d);
    EXPECT_EQ(tidy_pocl_cache(d.string()), 0u);
    EXPECT_FALSE(fs::exists(d)) << "the tidying made the directory";
    EXPECT_EQ(tidy_pocl_cache(""), 0u);
}
