// test_transfer.cpp — the facing-pair rule, the two transfer rules of the multi-path update, the chains a solve solves.
#include <gtest/gtest.h>

#include "engine/line_plan.h"
#include "engine/multipath_transfer.h"
#include "engine/visibility_list.h"
#include "util/error.h"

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

// The receiver of patch `from`'s own send (not a mirror), or -1 when it does not send.
long long to_of(const std::vector<Send>& sends, std::uint32_t from) {
    for (const auto& s : sends)
        if (s.from == from && (s.to == kNoReceiver || !(s.to & kMirrorBit))) return s.to;
    return -1;
}
std::vector<std::uint32_t> mirrors_of(const std::vector<Send>& sends, std::uint32_t from) {
    std::vector<std::uint32_t> m;
    for (const auto& s : sends)
        if (s.from == from && s.to != kNoReceiver && (s.to & kMirrorBit)) m.push_back(s.to & ~kMirrorBit);
    return m;
}

TEST(VisibilityList, FacingPairsAndLostSends) {
    // along the line: 0 met from its back (faces forward), 1 met on its front (faces back):
    // a pair. 2 met on its front faces back toward 1's back: lost. 3 met from its back faces the
    // void ahead: lost.
    std::vector<MfHit> hits = {H(0.1f, 0, false), H(0.2f, 1, true), H(0.3f, 2, true),
                               H(0.4f, 3, false)};
    std::vector<Send> sends;
    append_sends(hits.data(), hits.size(), all_roles(4), sends);
    ASSERT_EQ(sends.size(), 4u);
    EXPECT_EQ(to_of(sends, 0), 1);
    EXPECT_EQ(to_of(sends, 1), 0);
    EXPECT_EQ(to_of(sends, 2), kNoReceiver);
    EXPECT_EQ(to_of(sends, 3), kNoReceiver);
}

TEST(VisibilityList, CoincidentCopiesAreOnePlaceWithMirrors) {
    // 0 faces forward; at 0.5 two copies of one face (1 and 2) face back: 1 pairs with 0, 2
    // takes the same power as a mirror and sends nothing; nothing leaks between the copies
    std::vector<MfHit> hits = {H(0.1f, 0, false), H(0.5f, 1, true), H(0.5f + 1e-7f, 2, true)};
    std::vector<Send> sends;
    append_sends(hits.data(), hits.size(), all_roles(3), sends);
    EXPECT_EQ(to_of(sends, 0), 1);
    EXPECT_EQ(to_of(sends, 1), 0);
    EXPECT_EQ(to_of(sends, 2), -1);
    EXPECT_EQ(mirrors_of(sends, 0), std::vector<std::uint32_t>{2});
}

TEST(VisibilityList, BackToBackSidesNeverSeeEachOther) {
    // the two sides of a wall (3 facing forward, 4 back), rounding having put the back-met side
    // first: one place, so 3 sends ahead to 5 and 4 back to 0
    std::vector<MfHit> hits = {H(0.1f, 0, false), H(0.5f, 3, false), H(0.5f + 1e-7f, 4, true),
                               H(0.9f, 5, true)};
    std::vector<Send> sends;
    append_sends(hits.data(), hits.size(), all_roles(6), sends);
    EXPECT_EQ(to_of(sends, 0), 4);
    EXPECT_EQ(to_of(sends, 4), 0);
    EXPECT_EQ(to_of(sends, 3), 5);
    EXPECT_EQ(to_of(sends, 5), 3);
}

// Roles with normals: patch i's normal normals[i], every patch static.
PatchRoles roles_with_normals(const std::vector<glm::vec3>& normals) {
    PatchRoles r = all_roles(normals.size());
    r.normal = normals;
    r.space.assign(normals.size(), kStaticSpace);
    return r;
}

TEST(VisibilityList, AClippedEdgeOfAClosedRoomIsTwoPlacesTheDoubleSidedFaceOne) {
    // a line clipping a closed room's edge from outside: into the floor (0, normal up, met from
    // its back) and out through the wall (1, normal -x, met on its front) 1e-7 later, less than
    // a rounding: the two walls face each other across the corner, nothing is lost
    std::vector<Send> sends;
    std::vector<MfHit> edge = {H(0.5f, 0, false), H(0.5f + 1e-7f, 1, true)};
    append_sends(edge.data(), edge.size(), roles_with_normals({{0, 1, 0}, {-1, 0, 0}}), sends);
    EXPECT_EQ(to_of(sends, 0), 1);
    EXPECT_EQ(to_of(sends, 1), 0);
    // the same hits on the two sides of one double-sided face (opposite normals): one place,
    // each side sends into the void on its own side
    sends.clear();
    append_sends(edge.data(), edge.size(), roles_with_normals({{0, 1, 0}, {0, -1, 0}}), sends);
    EXPECT_EQ(to_of(sends, 0), kNoReceiver);
    EXPECT_EQ(to_of(sends, 1), kNoReceiver);
    // a moving face against a static one: their normals at the frame are unknown here, one place
    sends.clear();
    PatchRoles mixed = roles_with_normals({{0, 1, 0}, {-1, 0, 0}});
    mixed.space[1] = 0;
    append_sends(edge.data(), edge.size(), mixed, sends);
    EXPECT_EQ(to_of(sends, 0), kNoReceiver);
}

TEST(VisibilityList, FacesMeetingAtAnEdgeStillSeeEachOther) {
    // a line grazing a corner: floor (0, met from its back) and wall (1, met on its front) a
    // hair apart, but more than a rounding: they face each other
    std::vector<MfHit> hits = {H(0.5f, 0, false), H(0.5f + 8e-7f, 1, true)};
    std::vector<Send> sends;
    append_sends(hits.data(), hits.size(), all_roles(2), sends);
    EXPECT_EQ(to_of(sends, 0), 1);
    EXPECT_EQ(to_of(sends, 1), 0);
}

TEST(MultipathTransfer, AMirrorAccumulatesButNeverHoldsUnshotPower) {
    MultipathCounters c(3, 1, {1, 1, 1, 0, 0, 0, 0, 0, 0}, {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f,
                                                          0.5f, 0.5f, 0.5f});
    std::vector<float> scratch;
    std::vector<Send> line = {{0, 1}, {0, 2 | kMirrorBit}};
    c.apply(line.data(), line.size(), 0, 1, scratch);
    EXPECT_FLOAT_EQ(c.accumulated(1, 0, 0), 0.5f);
    EXPECT_FLOAT_EQ(c.accumulated(2, 0, 0), 0.5f);
    EXPECT_FLOAT_EQ(c.unshot(1, 0, 0), 0.5f);
    EXPECT_FLOAT_EQ(c.unshot(2, 0, 0), 0.0f);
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

// The chain's end carries a patch's unshot power where an independent crossing sent: the
// crossing before the last in the chain, or a receiver drawn where the chain crossed the patch
// once (here patch 1 drawn; patch 2, where the power came from, takes nothing back). Chains are
// independent: a restarted chain knows nothing of the one before (patch 0's first-chain
// crossing towards patch 1 is forgotten) and ends exactly as a chain on fresh counters does.
TEST(MultipathTransfer, AChainEndsWithReceiversOfIndependentCrossings) {
    const std::vector<float> rho(9, 0.5f);
    const std::vector<float> exit = {0, 0, 0, 0, 0, 0, 1, 1, 1};
    std::vector<float> scratch;
    auto chain = [&](MultipathCounters& c) {
        std::vector<Send> bring = {{2, 0}, {0, 2}};  // patch 2 emits 1, patch 0 receives 0.5
        c.apply(bring.data(), bring.size(), 0, 1, scratch);
        EXPECT_FLOAT_EQ(c.unshot(0, 0, 0), 0.5f);
        EXPECT_EQ(c.needing_receivers({1, 1, 1}), std::vector<std::uint32_t>{0});
        EXPECT_TRUE(c.needing_receivers({0, 1, 1}).empty());  // a moving patch draws none
        c.give_receivers({0}, {1});
        c.close_chain();
    };
    MultipathCounters fresh(3, 1, exit, rho);
    chain(fresh);
    EXPECT_GT(fresh.accumulated(1, 0, 0), 0.2f);   // 0.25 and its further bounces
    EXPECT_LT(fresh.accumulated(2, 0, 0), 0.01f);  // nothing came back but bounces off patch 1

    MultipathCounters restarted(3, 1, exit, rho);
    std::vector<Send> first = {{0, 1}, {0, 2}, {2, 0}};  // an earlier chain crossing patch 0 twice
    restarted.apply(first.data(), first.size(), 0, 1, scratch);
    restarted.close_chain();
    restarted.restart(exit);
    chain(restarted);
    for (std::size_t p = 0; p < 3; ++p)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(restarted.accumulated(p, 0, c), fresh.accumulated(p, 0, c));
}

// The chain's end carries the unshot power along the receivers through every bounce: patch 0
// sends to 1, and 1 and 2 send to each other (a cycle of receivers), so what 0 held reaches 1
// and 2 as the whole geometric series, X1 = rho1 (X0 + X2), X2 = rho2 X1, channel by channel.
TEST(MultipathTransfer, TheChainsEndIsEveryBounceAlongTheReceivers) {
    const std::vector<float> rho = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.8f, 0.6f, 0.0f, 0.5f, 0.5f, 0.5f};
    const std::vector<float> exit = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1};
    MultipathCounters c(4, 1, exit, rho);
    std::vector<float> scratch;
    // each of patches 0, 1, 2 crossed twice (nothing to send yet): the crossing before the last
    // is where the chain's end sends
    const std::vector<Send> crossings = {{1, 2}, {1, 3}, {2, 1}, {2, 3}, {0, 1}, {0, 3}};
    for (const Send& s : crossings) c.apply(&s, 1, 0, 1, scratch);
    const Send emit{3, 0};  // patch 3 emits 1: patch 0 holds 0.5 unshot
    c.apply(&emit, 1, 0, 1, scratch);
    ASSERT_FLOAT_EQ(c.unshot(0, 0, 0), 0.5f);
    c.close_chain();
    for (int ch = 0; ch < 3; ++ch) {
        const double r2 = rho[6 + std::size_t(ch)];
        const double x1 = 0.25 / (1.0 - 0.5 * r2), x2 = r2 * x1;
        EXPECT_NEAR(c.accumulated(0, 0, ch), 0.5, 1e-7);
        EXPECT_NEAR(c.accumulated(1, 0, ch), x1, 1e-7) << "channel " << ch;
        EXPECT_NEAR(c.accumulated(2, 0, ch), x2, 1e-7) << "channel " << ch;
        EXPECT_EQ(c.accumulated(3, 0, ch), 0.0f);
        EXPECT_EQ(c.unshot(0, 0, ch), 0.0f);
    }
}

// The first shot's deposits over every frame are summed once per receiver while all of its
// deposits span every frame; the answer is the frame-by-frame sums, in the same order, to the
// bit (values whose sum depends on the order: 1e16 + 1 - 1e16), for either rule and one frame.
TEST(MultipathTransfer, FirstShotDepositsAreTheFrameByFrameSumsInTheirOrder) {
    struct Deposit {
        std::uint32_t j;
        int fa, fb;
        float phi;
    };
    const std::vector<Deposit> deposits = {{0, 0, 5, 1e16f}, {0, 0, 5, 1.0f},  {0, 2, 3, 3.0f}, {0, 0, 5, -1e16f},
                                           {0, 0, 5, 1.0f},  {1, 0, 5, 0.1f},  {1, 0, 5, 1e8f}, {1, 0, 5, -1e8f},
                                           {2, 1, 4, 7.0f},  {2, 0, 5, 1e16f}, {2, 0, 5, 1.0f}, {2, 0, 5, -1e16f}};
    for (const TransferRule rule : {TransferRule::MultiPath, TransferRule::Jacobi})
        for (const int frames : {5, 1}) {
            const std::size_t P = 3;
            MultipathCounters c(P, frames, std::vector<float>(3 * P, 0.0f), std::vector<float>(3 * P, 0.5f));
            c.set_rule(rule);
            std::vector<double> want(P * std::size_t(frames) * 3, 0.0);
            for (const Deposit& d : deposits) {
                const int fa = std::min(d.fa, frames - 1), fb = std::min(d.fb, frames);
                c.deposit(d.j, fa, fb, glm::vec3(d.phi, 2.0f * d.phi, 0.0f), 1.0f);
                for (int f = fa; f < fb; ++f)
                    for (int ch = 0; ch < 2; ++ch)
                        want[(d.j * std::size_t(frames) + std::size_t(f)) * 3 + std::size_t(ch)] +=
                            double(0.5f * (ch == 0 ? d.phi : 2.0f * d.phi));
            }
            c.end_deposits();
            for (std::size_t p = 0; p < P; ++p)
                for (int f = 0; f < frames; ++f)
                    for (int ch = 0; ch < 3; ++ch) {
                        const double w = want[(p * std::size_t(frames) + std::size_t(f)) * 3 + std::size_t(ch)];
                        // the multi-path rule banks the deposits; Jacobi holds them as accumulated power
                        const double got = rule == TransferRule::MultiPath
                                               ? c.state().total[(p * std::size_t(frames) + std::size_t(f)) * 3 + std::size_t(ch)]
                                               : double(c.accumulated(p, f, ch));
                        const double expect = rule == TransferRule::MultiPath ? w : double(static_cast<float>(w));
                        EXPECT_EQ(got, expect) << transfer_rule_name(rule) << ", " << frames << " frames, patch " << p
                                               << " frame " << f << " channel " << ch;
                    }
        }
}

// A first shot that is the same at every frame (most receivers: the moving objects shadow a few)
// is sent from one value, the others from their rows; either way a crossing sends its exit plus
// that frame's first shot, to the bit, also on counters restored from a checkpoint's state.
TEST(MultipathTransfer, AFirstShotAlikeAtEveryFrameIsSentAsItsRowWouldBe) {
    const int F = 4;
    const std::vector<float> exit = {0.25f, 0.5f, 0.125f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    MultipathCounters c(3, F, exit, std::vector<float>(9, 0.75f));
    c.deposit(0, 0, F, glm::vec3(0.3f, 0.7f, 1.1f), 0.1f);  // patch 0: one value at every frame
    c.deposit(1, 1, 3, glm::vec3(0.9f, 0.2f, 0.4f), 0.1f);  // patch 1: frames 1 and 2 only
    c.end_deposits();                                       // (patch 2: none)
    const std::vector<float> q = c.state().shot_exit;
    ASSERT_EQ(q.size(), std::size_t(3 * F * 3));
    MultipathCounters restored(3, F, exit, std::vector<float>(9, 0.75f));
    restored.restore(c.state());
    const std::vector<Send> line = {{0, 2}, {1, 2}, {2, 0}};
    std::vector<float> scratch;
    for (MultipathCounters* m : {&c, &restored}) {
        m->apply(line.data(), line.size(), 0, 1, scratch);  // frame 0 alone, then frames 1-3 together
        m->apply(line.data(), line.size(), 1, F, scratch);
        for (int f = 0; f < F; ++f)
            for (int ch = 0; ch < 3; ++ch) {
                const auto at = [&](std::size_t p) { return (p * std::size_t(F) + std::size_t(f)) * 3 + std::size_t(ch); };
                float into2 = 0.0f;  // what patch 2 accumulates: the two sends in the line's order
                into2 += 0.75f * ((exit[std::size_t(ch)] + q[at(0)]) + 0.0f);
                into2 += 0.75f * ((exit[3 + std::size_t(ch)] + q[at(1)]) + 0.0f);
                EXPECT_EQ(m->unshot(2, f, ch), into2) << "frame " << f << " channel " << ch;
                EXPECT_EQ(m->unshot(0, f, ch), 0.75f * ((exit[6 + std::size_t(ch)] + q[at(2)]) + 0.0f));
            }
    }
}

TEST(Chains, ASolveSolvesTheChainsItsOptionsName) {
    SolveOptions opt;
    opt.lines = 600000;
    opt.error_batches = 4;
    SolvedChains c = solved_chains(opt);  // 4 chains of 150k lines, all of them
    EXPECT_EQ(c.first, 0u);
    EXPECT_EQ(c.solved, 4u);
    EXPECT_EQ(c.total, 4u);
    opt.first_chain = 2;  // a part: chains 2 on
    c = solved_chains(opt);
    EXPECT_EQ(c.first, 2u);
    EXPECT_EQ(c.solved, 2u);
    opt.last_chain = 2;
    EXPECT_EQ(solved_chains(opt).solved, 1u);
    opt.first_chain = 4;  // past the end: none (solve refuses it)
    opt.last_chain = 9;
    EXPECT_EQ(solved_chains(opt).solved, 0u);
    opt.first_chain = 0;
    opt.lines = 200000;  // too few lines for two chains of 125k
    c = solved_chains(opt);
    EXPECT_EQ(c.total, 1u);
    EXPECT_EQ(c.solved, 1u);
}
