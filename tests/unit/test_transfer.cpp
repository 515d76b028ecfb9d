// test_transfer.cpp — the facing-pair rule and the two transfer rules of the multi-path update.
#include <gtest/gtest.h>

#include "engine/multipath_transfer.h"
#include "engine/visibility_list.h"

using namespace mflm;

namespace {
MfHit H(float t, std::uint32_t patch, bool front) {
    return MfHit{t, patch | (front ? MF_FRONT_BIT : 0u)};
}
PatchRoles all_roles(std::size_t n) {
    PatchRoles r;
    r.can_send.assign(n, 1);
    r.can_receive.assign(n, 1);
    return r;
}
}  // namespace

TEST(VisibilityList, FacingPairsAndLostSends) {
    // along the line: 0 met from its back (faces forward), 1 met on its front (faces back):
    // a pair. 2 met on its front faces back toward 1's back: lost. 3 met from its back faces the
    // void ahead: lost.
    std::vector<MfHit> hits = {H(0.1f, 0, false), H(0.2f, 1, true), H(0.3f, 2, true),
                               H(0.4f, 3, false)};
    std::vector<Send> sends;
    append_sends(hits.data(), hits.size(), all_roles(4), sends);
    ASSERT_EQ(sends.size(), 4u);
    EXPECT_EQ(sends[0].to, 1u);
    EXPECT_EQ(sends[1].to, 0u);
    EXPECT_EQ(sends[2].to, kNoReceiver);
    EXPECT_EQ(sends[3].to, kNoReceiver);
}

TEST(MultipathTransfer, EverySendUsesTheCountersFromBeforeTheLine) {
    // two patches facing each other, each holding unshot power from an earlier line
    MultipathCounters c(2, 1, {1, 1, 1, 0, 0, 0}, {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f});
    std::vector<float> scratch;
    std::vector<Send> first = {{0, 1}};
    c.apply(first.data(), first.size(), 0, 1, scratch);  // patch 1 receives 0.5
    EXPECT_FLOAT_EQ(c.unshot(1, 0, 0), 0.5f);
    std::vector<Send> both = {{0, 1}, {1, 0}};
    c.apply(both.data(), both.size(), 0, 1, scratch);
    // patch 0 sends exit 1 (unshot 0): patch 1 gets 0.5; patch 1 sends its 0.5 from before the
    // line: patch 0 gets 0.25. Delivering within the line would have bounced power back.
    EXPECT_FLOAT_EQ(c.unshot(1, 0, 0), 0.5f);
    EXPECT_FLOAT_EQ(c.unshot(0, 0, 0), 0.25f);
    EXPECT_FLOAT_EQ(c.accumulated(1, 0, 0), 1.0f);
    EXPECT_FLOAT_EQ(c.accumulated(0, 0, 0), 0.25f);
}

TEST(MultipathTransfer, LostSendsStillEmptyTheUnshotCounter) {
    MultipathCounters c(2, 3, {0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
    std::vector<float> scratch;
    std::vector<Send> give = {{1, 0}};
    MultipathCounters seed(2, 3, {0, 0, 0, 2, 2, 2}, {1, 1, 1, 1, 1, 1});
    seed.apply(give.data(), 1, 0, 3, scratch);  // patch 0 holds 2 at every frame
    EXPECT_FLOAT_EQ(seed.unshot(0, 2, 1), 2.0f);
    std::vector<Send> lost = {{0, kNoReceiver}};
    seed.apply(lost.data(), 1, 1, 2, scratch);  // frame 1 only
    EXPECT_FLOAT_EQ(seed.unshot(0, 1, 0), 0.0f);
    EXPECT_FLOAT_EQ(seed.unshot(0, 0, 0), 2.0f);
    EXPECT_FLOAT_EQ(seed.unshot(0, 2, 0), 2.0f);
    EXPECT_FLOAT_EQ(c.unshot(0, 0, 0), 0.0f);
}
