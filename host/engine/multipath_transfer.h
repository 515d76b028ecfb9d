// multipath_transfer.h — the global multi-path counters of every patch at every frame, laid out
// [patch][frame][rgb] so one send is a contiguous sweep over the frames.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "engine/visibility_list.h"

namespace mflm {

// How a crossing's power moves: the global multi-path method (every crossing sends its exit plus
// all its unshot power, which then waits for the patch's next crossing), or the global transfer
// (Jacobi) iteration: one bounce per pass over the lines, a crossing carrying the source of this
// iteration only.
enum class TransferRule { MultiPath, Jacobi };
inline const char* transfer_rule_name(TransferRule r) {
    return r == TransferRule::Jacobi ? "jacobi" : "multipath";
}

// Patches whose reflectance, emission or area changes from frame to frame (animated materials,
// deforming meshes), over the counters' frames: row[p] is patch p's row (-1: its exit,
// reflectance and area constant). reflectance and exit [row][frame][rgb], exit as power per
// crossing (MultipathCounters' exit); crossing_scale [row][frame]: the patch's area over its area
// at the frame, by which the power per crossing of what it received grows (S / (2 N A_f)).
struct FrameVarying {
    std::vector<std::int32_t> row;  // empty: no patch changes
    std::vector<float> reflectance, exit, crossing_scale;
};

class MultipathCounters {
public:
    // a receiver slot of a patch not yet crossed (the mirror bit set: never a receiver recorded)
    static constexpr std::uint32_t kNotCrossed = 0xfffffffeu;
    // exit: power a patch injects per crossing (3 per patch, constant over frames);
    // reflectance: 3 per patch; `varying`: the patches whose exit, reflectance or area change from
    // frame to frame (their exit here is not used).
    MultipathCounters(std::size_t patches, int frames, std::vector<float> exit,
                      std::vector<float> reflectance, FrameVarying varying = {});
    // As if new, with this exit (the next chain of a solve; varying_exit: the varying patches'
    // rows, as FrameVarying::exit), keeping the memory: fresh counters of a many-frame solve
    // cost more in page faults than their transfer. Nothing of the chain before is kept, its
    // receivers neither: chains are independent, so any of them can be solved apart (a chain
    // part, mflm merge).
    void restart(std::vector<float> exit, std::vector<float> varying_exit = {});

    // Applies one line's sends to frames [fa, fb): all sends are computed from the counters as
    // they were before the line, then delivered (so power never bounces within one line). `scratch` is the
    // caller's buffer, so threads working on disjoint frame ranges share nothing.
    void apply(const Send* sends, std::size_t n, int fa, int fb, std::vector<float>& scratch);
    // Asks the caches for the counters these sends will touch at frames [fa, fb): a line's
    // patches lie scattered over the counters, so the transfer waits on memory, not on
    // arithmetic, unless the next line's rows are on their way while this one is applied.
    // Counters that fit in a core's cache (kPrefetchAbove bytes) are not worth the asking.
    void prefetch(const Send* sends, std::size_t n, int fa, int fb) const;
    static constexpr std::size_t kPrefetchAbove = std::size_t(1) << 20;

    // First shot: patch j receives power `phi` (before its reflectance) at frames [fa, fb).
    // The reflected part is accumulated, and becomes patch j's emission on the global lines:
    // `per_crossing` converts power into power per crossing (S / (2 N A_j); a deforming patch's
    // times its FrameVarying crossing scale at each frame), so the global
    // lines start from the first-shot distribution instead of carrying it as one lump.
    // Deposits are summed in double (a patch may take millions) until end_deposits().
    void deposit(std::uint32_t j, int fa, int fb, glm::vec3 phi, float per_crossing);
    // From now on no crossing injects emission (exit and first-shot exit are zero): the lines
    // only carry on the unshot power. Called again, it does nothing.
    void stop_emission();

    // First shot onto a mirror (a coincident copy of the receiver): accumulated, never sent.
    void deposit_mirror(std::uint32_t j, int fa, int fb, glm::vec3 phi);
    // Ends the first shot: its reflected power joins the accumulated total and, per crossing,
    // the exit the global lines carry.
    void end_deposits();
    // Multi-path: moves the float accumulators into the double totals. The solver banks often
    // enough that a float sum takes about kBankAdditions small additions at most (a float sum
    // of 1e8 crossings stalls once the increments fall under half its last digit).
    void bank_accumulated();
    // The same for frames [fa, fb) only: threads owning disjoint frames bank their own.
    void bank_accumulated(int fa, int fb);
    // Multi-path: ends a chain. The power a patch still holds unshot would go, at its next
    // crossing, where its crossings send. It came in by its last crossing's line, whose
    // receiver is where it came from; any other crossing is an independent line, so the
    // receiver of the chain's first crossing of the patch (kept frame by frame: written on the
    // first crossing, marked on the second, only read after -- a crossing before the last would
    // be written on every one) is a fair draw of where the power would go: it is carried there (reflected, and
    // again from there, every bounce to the last: the receivers make a functional graph,
    // solved exactly in one pass).
    // Without it every chain ends short by the power it had not yet carried (1% of a furnished
    // room's radiosity at 125k lines a chain); a pocket (a lamp just under a ceiling) keeps its
    // own. The unshot counters are cleared. Jacobi iterates to convergence instead: only the
    // mirrors' share of the last bounce is added. The frames split over `threads` threads (the
    // result does not depend on it).
    void close_chain(int threads = 1);
    // Patches that hold unshot power at a frame where no crossing but the last is known (crossed
    // once in the chain: the line their power came by), among those `may_draw` marks; a
    // fair receiver is drawn for them (draw_receivers) and given before close_chain.
    std::vector<std::uint32_t> needing_receivers(const std::vector<std::uint8_t>& may_draw) const;
    // drawn[s][frame] for patch sources[s], taken where no crossing but the last is known
    void give_receivers(const std::vector<std::uint32_t>& sources,
                        const std::vector<std::uint32_t>& drawn);
    // additions a float sum takes between banks: the solver banks every kBankAdditions / c
    // lines, c the crossings per line of the scene's largest patch (bank_period in solver.cpp)
    static constexpr std::uint32_t kBankAdditions = 4096;

    // Global transfer: ends an iteration. What was received becomes the next iteration's source,
    // carried by the patch's crossings counted in the first pass (S_i / n_i, so the estimated
    // transport never creates power); before any pass (banking the first shot) the expected
    // crossings are used instead: per_crossing[p] = S / (2 N A_p). The emission's part is spent,
    // and the received power joins the accumulated total.
    // (Jacobi's crossing counts are allocated here, before any transfer thread counts into them)
    void set_rule(TransferRule rule);
    TransferRule rule() const { return rule_; }
    // returns the power received in the iteration just ended (rgb summed over patches and frames)
    // (spend_emission false keeps the constant emission for the coming iteration: used to bank
    // the first shot before the first pass)
    double next_iteration(const std::vector<float>& per_crossing, bool spend_emission = true);

    int frames() const { return frames_; }
    std::size_t patches() const { return patches_; }
    // accumulated (received, reflected) power of patch p at frame f, channel c
    float accumulated(std::size_t p, int f, int c) const {
        const std::size_t i = (p * std::size_t(frames_) + std::size_t(f)) * 3 + std::size_t(c);
        return static_cast<float>(total_[i] + double(acc_[i]));
    }
    // accumulated(p, f, c) for frames [f0, f1) of every patch, out[f - f0][p][rgb] in double: read
    // along the [patch][frame][rgb] tables once, not a cache line a value
    void accumulated_frames(int f0, int f1, double* out) const;
    float unshot(std::size_t p, int f, int c) const {
        return unshot_[(p * std::size_t(frames_) + std::size_t(f)) * 3 + std::size_t(c)];
    }
    // The evolving state under the multi-path rule, for checkpoints: restore(state()) on fresh
    // counters of the same scene continues the transfer bit for bit.
    struct State {
        std::vector<float> unshot, accumulated, shot_exit;
        std::vector<double> total;
        std::vector<std::uint32_t> receivers;  // [patch][frame], receivers_' codes
    };
    State state() const;
    // throws InputError when the sizes do not fit these counters
    void restore(State s);

    std::size_t bytes() const {
        return (unshot_.size() + acc_.size() + shot_exit_.size() + shot_value_.size()) * sizeof(float) +
               shot_uniform_.size() +
               (total_.size() + deposit_.size() + mirror_deposit_.size() + uniform_deposit_.size()) * sizeof(double) +
               mirror_rows_.size() * sizeof(std::int32_t) +
               deposit_rows_.size() +
               receivers_.size() * sizeof(std::uint32_t);
    }

private:
    // apply()'s three sweeps over frames [fa, fa + w / 3); W > 0 fixes the width at compile time;
    // kVarying: some patches' reflectance changes from frame to frame (rho_row)
    template <std::size_t W, bool kVarying>
    void apply_sweeps(const Send* sends, std::size_t n, int fa, std::size_t w, std::vector<float>& scratch);
    void apply_jacobi(const Send* sends, std::size_t n, int fa, int fb);
    // the varying patches' exit joins the per-frame exit (shot_exit_)
    void add_varying_exit();
    // After every change of shot_exit_: which patches' rows hold one value at every frame (most
    // patches: the dynamic objects shadow a few), kept in shot_value_, so the sweeps read three
    // numbers instead of the row and the row is never fetched.
    void note_uniform_shot_rows();
    // patch j's reflectance row at frames off / 3.., null when it is constant (rho_)
    const float* rho_row(std::uint32_t j, std::size_t off) const {
        return row_.empty() || row_[j] < 0 ? nullptr
                                           : rho_rows_.data() + std::size_t(row_[j]) * std::size_t(frames_) * 3 + off;
    }
    float rho_at(std::uint32_t j, std::size_t f, int c) const {
        const float* r = rho_row(j, 3 * f);
        return r ? r[c] : rho_[3 * std::size_t(j) + std::size_t(c)];
    }
    void check_receivers(const std::vector<std::uint32_t>& r) const;
    // one transfer thread's columns at a chain's end, kept from chain to chain (so the pages of a
    // few tens of megabytes are not given back and faulted in again each chain)
    struct ChainEndScratch {
        std::vector<double> held, X;
        std::vector<float> rho;
        std::vector<std::uint32_t> receivers, in, order;
    };
    std::vector<ChainEndScratch> chain_end_scratch_;
    // close_chain for frames [f0, f1), in the columns of `s`
    void close_frames(int f0, int f1, ChainEndScratch& s);
    // close_frames' closed form around the cycle of receivers through c0, channel c
    static void close_cycle(std::uint32_t c0, int c, const std::uint32_t* to,
                            const std::vector<float>& rho, std::vector<double>& X);
    static constexpr int kMaxClosingBounces = 256;
    // where close_chain carries patch p's unshot power at frame f (kNoReceiver: the void)
    std::uint32_t completion_receiver(std::size_t p, std::size_t f) const;

    std::size_t patches_;
    int frames_;
    std::vector<float> exit_, rho_;
    std::vector<float> unshot_, acc_;
    // [patch][frame][rgb], the exit that changes from frame to frame: the first shot's, and the
    // emission of animated emitters; empty until used
    std::vector<float> shot_exit_;
    std::vector<std::uint8_t> shot_uniform_;  // per patch (empty with shot_exit_): its row one value
    std::vector<float> shot_value_;           // that value, 3 per patch
    std::vector<std::int32_t> row_;       // FrameVarying::row
    std::vector<float> rho_rows_, exit_rows_, scale_rows_;
    // patch p's crossing scale at frame f (FrameVarying::crossing_scale; 1 without a row)
    float crossing_scale(std::size_t p, std::size_t f) const {
        return row_.empty() || row_[p] < 0 ? 1.0f : scale_rows_[std::size_t(row_[p]) * std::size_t(frames_) + f];
    }
    TransferRule rule_ = TransferRule::MultiPath;
    bool prefetching_;  // the float counters are larger than kPrefetchAbove
    std::vector<double> total_;     // banked accumulated power (Jacobi: the iterations ended)
    // [patch][frame]: kNotCrossed, or the receiver of the patch's first crossing in the chain
    // (kVoidCode: the void), with kAgainBit once the patch is crossed again (the first crossing
    // is then not the last: a fair receiver)
    std::vector<std::uint32_t> receivers_;
    static constexpr std::uint32_t kAgainBit = 0x40000000u, kVoidCode = 0x3fffffffu;
    static std::uint32_t receiver_code(std::uint32_t j) { return j == kNoReceiver ? kVoidCode : j; }
    static std::uint32_t receiver_of(std::uint32_t code) {
        code &= ~kAgainBit;
        return code == kVoidCode ? kNoReceiver : code;
    }
    static bool crossed_again(std::uint32_t code) { return code != kNotCrossed && (code & kAgainBit); }
    // per patch: its frames crossed again (receivers_ then only read: at all frames, not even
    // read); threads owning disjoint frames add to it
    std::unique_ptr<std::atomic<std::uint32_t>[]> settled_;
    void count_settled();  // from receivers_ (a restored state)
    std::vector<double> deposit_;   // Jacobi: first-shot power received, until end_deposits()
                                    // (the multi-path rule deposits straight into total_)
    bool deposited_ = false;
    std::vector<float> deposit_per_crossing_;
    // per patch, until end_deposits(): whether its row of deposits is untouched, one sum alike
    // at every frame (kept in uniform_deposit_, three a patch) or written frame by frame
    static constexpr std::uint8_t kRowUntouched = 0, kRowUniform = 1, kRowPerFrame = 2;
    std::vector<std::uint8_t> deposit_rows_;
    std::vector<double> uniform_deposit_;
    // first-shot power onto mirrors, until end_deposits(): a row [frame][rgb] for each patch
    // met as a mirror (mirror_rows_[p], -1: none; empty: no mirror met)
    std::vector<double> mirror_deposit_;
    std::vector<std::int32_t> mirror_rows_;
    void clear_mirror_deposits();
    bool emitting_ = true;
    std::vector<float> crossings_;  // Jacobi: crossings of each patch at each frame (first pass)
    bool counting_ = true;          // Jacobi: the first pass counts crossings
};

}  // namespace mflm
