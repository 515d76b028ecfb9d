// test_pocl_tidy.cpp — PoCL's stale empty temporaries are removed from its cache, and nothing else:
// not a young one (being written), not one with bytes, not another name; and at most once a day.
#include <gtest/gtest.h>

#include <chrono>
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
    make_file(d / "tempfile_old1", "", std::chrono::minutes(120));
    make_file(d / "tempfile_old2", "", std::chrono::minutes(61));
    make_file(d / "tempfile_young", "", std::chrono::minutes(5));
    make_file(d / "tempfile_full", "kernel bytes", std::chrono::minutes(120));
    make_file(d / "program.so", "", std::chrono::minutes(120));
    fs::create_directories(d / "tempfile_dir");
    EXPECT_EQ(tidy_pocl_cache(d.string()), 2u);
    EXPECT_FALSE(fs::exists(d / "tempfile_old1"));
    EXPECT_FALSE(fs::exists(d / "tempfile_old2"));
    EXPECT_TRUE(fs::exists(d / "tempfile_young"));
    EXPECT_TRUE(fs::exists(d / "tempfile_full"));
    EXPECT_TRUE(fs::exists(d / "program.so"));
    EXPECT_TRUE(fs::exists(d / "tempfile_dir"));
    fs::remove_all(d);
}

TEST(PoclTidy, TidiesAtMostOnceADay) {
    const fs::path d = fresh_dir("daily");
    make_file(d / "tempfile_a", "", std::chrono::minutes(120));
    EXPECT_EQ(tidy_pocl_cache(d.string()), 1u);
    make_file(d / "tempfile_b", "", std::chrono::minutes(120));
    EXPECT_EQ(tidy_pocl_cache(d.string()), 0u) << "tidied again within the day";
    EXPECT_TRUE(fs::exists(d / "tempfile_b"));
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
