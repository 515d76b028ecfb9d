// multipath_chain_end.cpp — the end of a chain of global lines (MultipathCounters::close_chain):
// the power each patch still holds unshot carried where its crossings send, through receivers
// drawn for the patches crossed once.
#include <algorithm>

#include "engine/multipath_transfer.h"
#include "util/error.h"
#include "util/parallel.h"

namespace mflm {

std::uint32_t MultipathCounters::completion_receiver(std::size_t p, std::size_t f) const {
    // the first crossing, crossed again (or, crossed once in the chain, drawn: give_receivers);
    // else only the line the power came by, which carries it back where it came from (a moving
    // patch crossed once)
    const std::uint32_t code = receivers_[p * std::size_t(frames_) + f];
    return code == kNotCrossed ? kNoReceiver : receiver_of(code);
}

std::vector<std::uint32_t> MultipathCounters::needing_receivers(
    const std::vector<std::uint8_t>& may_draw) const {
    std::vector<std::uint32_t> out;
    const std::size_t F = std::size_t(frames_);
    for (std::size_t p = 0; p < patches_; ++p) {
        if (!may_draw[p]) continue;
        const std::uint32_t* first = &receivers_[p * F];
        const float* u = &unshot_[p * F * 3];
        for (std::size_t f = 0; f < F; ++f)
            if (!crossed_again(first[f]) && u[3 * f] + u[3 * f + 1] + u[3 * f + 2] > 0.0f) {
                out.push_back(std::uint32_t(p));
                break;
            }
    }
    return out;
}

void MultipathCounters::give_receivers(const std::vector<std::uint32_t>& sources,
                                       const std::vector<std::uint32_t>& drawn) {
    const std::size_t F = std::size_t(frames_);
    MFLM_CHECK(drawn.size() == sources.size() * F, drawn.size() << " receivers for " << sources.size());
    for (std::size_t s = 0; s < sources.size(); ++s) {
        std::uint32_t* first = &receivers_[std::size_t(sources[s]) * F];
        const float* u = &unshot_[std::size_t(sources[s]) * F * 3];
        // only at the frames that need one (needing_receivers' rule, frame by frame), as a frame
        // solved alone draws them
        for (std::size_t f = 0; f < F; ++f)
            if (!crossed_again(first[f]) && u[3 * f] + u[3 * f + 1] + u[3 * f + 2] > 0.0f)
                first[f] = receiver_code(drawn[s * F + f]) | kAgainBit;
    }
}

void MultipathCounters::close_chain(int threads) {
    if (rule_ == TransferRule::Jacobi) {  // the mirrors' share of the last bounce
        for (std::size_t i = 0; i < unshot_.size(); ++i) total_[i] += double(unshot_[i]);
        std::fill(unshot_.begin(), unshot_.end(), 0.0f);
        return;
    }
    bank_accumulated();
    // each frame on its own (a frame solved alone ends as it does among others), so the frames
    // split over threads, each thread its own frames and buffers
    const int F = frames_;
    const int T = std::max(1, std::min(threads, F));
    if (chain_end_scratch_.size() < std::size_t(T)) chain_end_scratch_.resize(std::size_t(T));
    run_on_threads(T, [&](int t) { close_frames(F * t / T, F * (t + 1) / T, chain_end_scratch_[std::size_t(t)]); });
    std::fill(unshot_.begin(), unshot_.end(), 0.0f);
}

void MultipathCounters::close_frames(int f0, int f1, ChainEndScratch& s) {
    // One frame at a time, its column of the [patch][frame][rgb] tables gathered into arrays of
    // the patches (a core's cache; kCloseAtOnce frames' columns read and written along the rows
    // together, not a cache line a value). Each patch sends all it holds to one receiver `to`, which
    // keeps its reflectance's share to send on: the receivers make a functional graph (trees
    // feeding cycles), and what every patch ever holds, X[j] = held[j] + rho[j] * sum of X[p]
    // over p with to[p] = j, is solved exactly in one pass -- the trees leaves first, then each
    // cycle in closed form -- instead of bounce after bounce. X - held is what the bounces add to
    // the patch's radiosity.
    constexpr std::size_t kCloseAtOnce = 8;
    const std::size_t F = std::size_t(frames_), P = patches_;
    const std::size_t at_once = std::min(kCloseAtOnce, std::size_t(std::max(0, f1 - f0)));  // (no more columns than frames)
    // every element is written before it is read: resizing keeps the pages of the last chain
    s.held.resize(at_once * 3 * P);
    s.X.resize(3 * P);
    s.rho.resize(3 * P);
    s.receivers.resize(at_once * P);
    s.in.resize(P);
    s.order.reserve(P);
    std::vector<double>& held = s.held;
    std::vector<double>& X = s.X;
    std::vector<float>& rho = s.rho;
    std::vector<std::uint32_t>& receivers = s.receivers;
    std::vector<std::uint32_t>& in = s.in;
    std::vector<std::uint32_t>& order = s.order;
    // the reflectances, frame by frame only where some patch's change (rho_at)
    auto gather_rho = [&](std::size_t f) {
        for (std::size_t p = 0; p < P; ++p)
            for (std::size_t c = 0; c < 3; ++c) rho[3 * p + c] = rho_at(std::uint32_t(p), f, int(c));
    };
    if (row_.empty()) gather_rho(0);
    for (std::size_t b0 = std::size_t(f0); b0 < std::size_t(f1); b0 += kCloseAtOnce) {
        const std::size_t b1 = std::min(std::size_t(f1), b0 + kCloseAtOnce);
        for (std::size_t p = 0; p < P; ++p)
            for (std::size_t f = b0; f < b1; ++f) {
                for (std::size_t c = 0; c < 3; ++c) held[(f - b0) * 3 * P + 3 * p + c] = double(unshot_[(p * F + f) * 3 + c]);
                receivers[(f - b0) * P + p] = completion_receiver(p, f);
            }
        for (std::size_t f = b0; f < b1; ++f) {
            const double* h = held.data() + (f - b0) * 3 * P;
            const std::uint32_t* to = receivers.data() + (f - b0) * P;
            if (!row_.empty()) gather_rho(f);
            std::fill(in.begin(), in.end(), 0u);
            std::copy(h, h + 3 * P, X.begin());
            for (std::size_t p = 0; p < P; ++p)
                if (to[p] != kNoReceiver) ++in[to[p]];
            // the trees: a patch no one sends to is final; it passes its share on (Kahn's order)
            order.clear();
            for (std::size_t p = 0; p < P; ++p)
                if (in[p] == 0) order.push_back(std::uint32_t(p));
            for (std::size_t k = 0; k < order.size(); ++k) {
                const std::uint32_t p = order[k], j = to[p];
                if (j == kNoReceiver) continue;  // the void
                for (int c = 0; c < 3; ++c) X[3 * j + c] += double(rho[3 * j + c]) * X[3 * p + c];
                if (--in[j] == 0) order.push_back(j);
            }
            // the cycles: what is left has one sender on its cycle; around a cycle c_0 .. c_{L-1}
            // (to[c_k] = c_{k+1}), X[c_0] = (a_0 + rho_0 a_{L-1} + rho_0 rho_{L-1} a_{L-2} + ...) /
            // (1 - the product of the rho), a_k what c_k holds from its own and its trees
            for (std::size_t p0 = 0; p0 < P; ++p0) {
                if (in[p0] == 0) continue;
                for (int c = 0; c < 3; ++c) close_cycle(std::uint32_t(p0), c, to, rho, X);
                for (std::uint32_t q = std::uint32_t(p0); in[q] != 0; q = to[q]) in[q] = 0;
            }
            // what the bounces add, kept in the frame's column until the rows are written
            double* added = held.data() + (f - b0) * 3 * P;
            for (std::size_t i = 0; i < 3 * P; ++i) added[i] = X[i] - added[i];
        }
        for (std::size_t p = 0; p < P; ++p)
            for (std::size_t f = b0; f < b1; ++f)
                for (std::size_t c = 0; c < 3; ++c) total_[(p * F + f) * 3 + c] += held[(f - b0) * 3 * P + 3 * p + c];
    }
}

void MultipathCounters::close_cycle(std::uint32_t c0, int c, const std::uint32_t* to,
                                    const std::vector<float>& rho, std::vector<double>& X) {
    // walking backwards from c0 is walking the cycle forward from c0's successor: the sum
    // a_0 + rho_0 (a_{L-1} + rho_{L-1} (a_{L-2} + ...)) by Horner's rule along the cycle
    double sum = 0.0, gain = 1.0;  // sum of the a's brought to c_k by the cycle, product of rho
    std::size_t length = 0;
    std::uint32_t q = to[c0];
    for (;;) {  // q = c_1, c_2, ..., c_{L-1}, then c_0
        sum = double(rho[3 * q + std::size_t(c)]) * sum + X[3 * q + std::size_t(c)];
        gain *= double(rho[3 * q + std::size_t(c)]);
        ++length;
        if (q == c0) break;
        q = to[q];
    }
    // sum = a_0 + rho_0 a_{L-1} + ... + rho_0 .. rho_2 a_1 (each a_k once); gain = prod of rho.
    // The trips around the cycle, 1 / (1 - gain), are capped at kMaxClosingBounces bounces' worth
    // (a cycle that reflects everything would keep its power for ever), continuously in the gain.
    const double cap = double(kMaxClosingBounces) / double(length);
    const double trips = gain < 1.0 - 1.0 / cap ? 1.0 / (1.0 - gain) : cap;
    double x = sum * trips;  // X[c_0]
    X[3 * c0 + std::size_t(c)] = x;
    for (q = to[c0]; q != c0; q = to[q]) {
        x = X[3 * q + std::size_t(c)] + double(rho[3 * q + std::size_t(c)]) * x;
        X[3 * q + std::size_t(c)] = x;
    }
}

}  // namespace mflm
