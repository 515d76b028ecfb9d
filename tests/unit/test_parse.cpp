// test_parse.cpp — line counts and frame ranges from the command line.
#include <gtest/gtest.h>

#include "util/error.h"
#include "util/parse.h"

using namespace mflm;

TEST(Parse, Counts) {
    EXPECT_EQ(parse_count("200000", "--lines"), 200000u);
    EXPECT_EQ(parse_count("2e5", "--lines"), 200000u);
    EXPECT_EQ(parse_count("200k", "--lines"), 200000u);
    EXPECT_EQ(parse_count("2M", "--lines"), 2000000u);
    EXPECT_EQ(parse_count("1.5M", "--lines"), 1500000u);
    for (const char* bad : {"", "abc", "-5", "0", "1.5", "2x", "1e99", "k"})
        EXPECT_THROW(parse_count(bad, "--lines"), UsageError) << bad;
}

TEST(Parse, FrameRanges) {
    EXPECT_EQ(parse_frame_range("3", "--frames"), std::make_pair(3, 3));
    EXPECT_EQ(parse_frame_range("0-47", "--frames"), std::make_pair(0, 47));
    for (const char* bad : {"", "a-b", "5-2", "-3", "1-", "1--2"})
        EXPECT_THROW(parse_frame_range(bad, "--frames"), UsageError) << bad;
}
