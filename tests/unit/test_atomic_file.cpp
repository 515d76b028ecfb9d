// test_atomic_file.cpp — every output (.radani, checkpoint, images, plots, profile, study
// tables) goes through one writer: the target appears whole or keeps its old content, and no
// temporary is left behind, whether the write succeeds, reports a failure or throws.
#include <gtest/gtest.h>

#include <filesystem>
#include <fcntl.h>
#include <fstream>
#include <unistd.h>
#include <stdexcept>

#include "support/test_util.h"
#include "util/atomic_file.h"
#include "util/error.h"

using namespace mflm;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
    const fs::path d = mflm::testing::temp_path(name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::size_t entries(const fs::path& d) {
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(d)) n += e.exists() ? 1 : 0;
    return n;
}

}  // namespace

TEST(AtomicFile, TheTargetIsWholeOrUntouchedAndNoTemporaryStays) {
    const fs::path d = fresh_dir("atomic");
    const std::string target = (d / "table.csv").string();
    write_text_atomically(target, "the table", "first\n");
    EXPECT_EQ(slurp(target), "first\n");
    EXPECT_EQ(entries(d), 1u);

    std::string seen_tmp;
    // a writer that fails: the old content stays, the temporary is gone, the error names both
    try {
        write_atomically(target, "the table", [&](const std::string& tmp, std::string* why) {
            seen_tmp = tmp;
            std::ofstream(tmp) << "half";
            *why = "out of ink";
            return false;
        });
        ADD_FAILURE() << "a failed write was accepted";
    } catch (const EnvironmentError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(target), std::string::npos) << m;
        EXPECT_NE(m.find("the table"), std::string::npos) << m;
        EXPECT_NE(m.find("out of ink"), std::string::npos) << m;
    }
    EXPECT_EQ(slurp(target), "first\n");
    EXPECT_EQ(entries(d), 1u);
    // the temporary sits beside the target and keeps its extension (writers choosing the format
    // by it), under a name of its own
    EXPECT_EQ(fs::path(seen_tmp).parent_path(), d);
    EXPECT_EQ(fs::path(seen_tmp).extension(), ".csv");
    EXPECT_NE(seen_tmp, target);

    // a writer that throws: the same, and its exception comes through
    EXPECT_THROW(write_atomically(target, "the table",
                                  [&](const std::string& tmp, std::string*) -> bool {
                                      std::ofstream(tmp) << "half";
                                      throw std::runtime_error("boom");
                                  }),
                 std::runtime_error);
    EXPECT_EQ(slurp(target), "first\n");
    EXPECT_EQ(entries(d), 1u);

    // two writes in a row never share a temporary
    std::string a, b;
    write_atomically(target, "t", [&](const std::string& tmp, std::string*) {
        a = tmp;
        std::ofstream(tmp) << "a";
        return true;
    });
    write_atomically(target, "t", [&](const std::string& tmp, std::string*) {
        b = tmp;
        std::ofstream(tmp) << "b";
        return true;
    });
    EXPECT_NE(a, b);
    EXPECT_EQ(slurp(target), "b");

    // a directory that is not there: an EnvironmentError, nothing created
    EXPECT_THROW(write_file_atomically((d / "no" / "x.bin").string(), {1, 2, 3}), EnvironmentError);
    EXPECT_EQ(entries(d), 1u);
}

TEST(AtomicFile, AFileWrittenInStepsAppearsOnlyWhenCommitted) {
    const fs::path d = fresh_dir("atomic_steps");
    const std::string target = (d / "out.radani").string();
    write_text_atomically(target, "the output", "old");
    {  // filled but never committed (a solve that failed after its file was begun)
        AtomicFile f(target, "the output");
        std::ofstream(f.tmp()) << "half";
        EXPECT_EQ(entries(d), 2u);
        EXPECT_EQ(fs::path(f.tmp()).extension(), ".radani");
    }
    EXPECT_EQ(slurp(target), "old");
    EXPECT_EQ(entries(d), 1u);
    {  // the filler's failure: the old content stays and the message says why
        AtomicFile f(target, "the output");
        std::ofstream(f.tmp()) << "half";
        try {
            f.commit(false, "disk on fire");
            ADD_FAILURE() << "a failed fill was committed";
        } catch (const EnvironmentError& e) {
            EXPECT_NE(std::string(e.what()).find("disk on fire"), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(slurp(target), "old");
    EXPECT_EQ(entries(d), 1u);
    {
        AtomicFile f(target, "the output");
        std::ofstream(f.tmp()) << "new";
        EXPECT_EQ(slurp(target), "old");  // (nothing in place before the commit)
        f.commit(true, "");
        EXPECT_THROW(f.commit(true, ""), InternalError);
    }
    EXPECT_EQ(slurp(target), "new");
    EXPECT_EQ(entries(d), 1u);
}

TEST(AtomicFile, AStreamIsUnnamedUntilCommittedWhereTheFilesystemAllows) {
    const fs::path d = fresh_dir("atomic_stream");
    const std::string target = (d / "out.radani").string();
    {  // begun, never committed: nothing stays (an unnamed file, or the named one removed)
        AtomicFile f(target, "the output");
        std::FILE* fp = f.stream();
        ASSERT_NE(fp, nullptr);
        EXPECT_GE(std::fputs("half", fp), 0);
    }
    EXPECT_EQ(entries(d), 0u);
    AtomicFile f(target, "the output");
    std::FILE* fp = f.stream(true);
    const int probe = ::open(d.c_str(), O_TMPFILE | O_WRONLY, 0600);
    if (probe >= 0) {  // this filesystem has unnamed files: the stream is one, invisible until committed
        ::close(probe);
        ASSERT_NE(fp, nullptr);
        EXPECT_EQ(f.stream(), fp);
        EXPECT_GE(std::fputs("whole", fp), 0);
        EXPECT_EQ(entries(d), 0u);
        std::ofstream(f.tmp()) << "a dead process's";  // its name taken by a leftover: replaced
    } else {  // none: unnamed_only opens nothing; the named temporary is the fallback
        EXPECT_EQ(fp, nullptr);
        fp = f.stream();
        ASSERT_NE(fp, nullptr);
        EXPECT_GE(std::fputs("whole", fp), 0);
        EXPECT_TRUE(fs::exists(f.tmp()));
    }
    f.commit(true, "");
    EXPECT_EQ(slurp(target), "whole");
    EXPECT_EQ(entries(d), 1u);
    // what can be known before the work: a directory that takes the file, or why not
    EXPECT_EQ(AtomicFile(target, "the output").unwritable(), "");
    EXPECT_NE(AtomicFile("/proc/self/x.radani", "the output").unwritable(), "");
    EXPECT_NE(AtomicFile((d / "no" / "x.radani").string(), "the output").unwritable(), "");
    // a directory that is not there: said at the commit, nothing created
    AtomicFile missing((d / "no" / "x.radani").string(), "the output");
    EXPECT_EQ(missing.stream(), nullptr);
    EXPECT_THROW(missing.commit(true, ""), EnvironmentError);
}
