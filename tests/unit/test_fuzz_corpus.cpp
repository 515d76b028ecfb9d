// test_fuzz_corpus.cpp — the fuzzers' kept corpus (and the inputs that once crashed them) replayed
// through the same targets on every test run: each input is accepted or cleanly refused.
#include <gtest/gtest.h>

#include <filesystem>
#include "fuzz/fuzz_targets.h"
#include "io/binary_file.h"

namespace {

namespace fs = std::filesystem;

// Replays every file of the corpus folder; returns {accepted, refused}.
std::pair<int, int> replay(const std::string& folder, bool (*target)(const std::uint8_t*, std::size_t)) {
    int accepted = 0, refused = 0;
    for (const auto& e : fs::directory_iterator(fs::path(MFLM_FUZZ_CORPUS) / folder)) {
        SCOPED_TRACE(e.path().string());
        const auto b = mflm::read_whole_file(e.path().string(), "corpus input");
        bool ok = false;
        EXPECT_NO_THROW(ok = target(b.data(), b.size()));
        (ok ? accepted : refused)++;
    }
    return {accepted, refused};
}

TEST(FuzzCorpus, SceneInputsAreAcceptedOrRefusedCleanly) {
    auto [accepted, refused] = replay("scene", mflm::fuzz::scene_target);
    std::printf("scene corpus: %d accepted, %d refused\n", accepted, refused);
    EXPECT_GE(accepted, 7);  // the seeds from data/ load
}

TEST(FuzzCorpus, RadaniInputsAreAcceptedOrRefusedCleanly) {
    auto [accepted, refused] = replay("radani", mflm::fuzz::radani_target);
    std::printf("radani corpus: %d accepted, %d refused\n", accepted, refused);
    EXPECT_GE(accepted, 3);
}

}  // namespace
