// multipath_chain_end.cpp — the end of a chain of global lines (MultipathCounters::close_chain):
// the power each patch still holds unshot carried where its crossings send, through receivers
// drawn for the patches crossed once.
#include <algorithm>

#include "engine/multipath_transfer.h"
#include "util/error.h"

namespace mflm {

std::uint32_t MultipathCounters::completion_receiver(std::size_t p, std::size_t f) const {
    // the crossing before the last (or, crossed once in the chain, drawn: give_receivers); else
    // only the line the power came by, which carries it back where it came from (a moving patch
    // crossed once)
    const std::uint32_t* before = &receivers_[2 * p * std::size_t(frames_) + f];
    const std::uint32_t last = before[frames_];
    if (*before != kNotCrossed) return *before;
    return last != kNotCrossed ? last : kNoReceiver;
}

std::vector<std::uint32_t> MultipathCounters::needing_receivers(
    const std::vector<std::uint8_t>& may_draw) const {
    std::vector<std::uint32_t> out;
    const std::size_t F = std::size_t(frames_);
    for (std::size_t p = 0; p < patches_; ++p) {
        if (!may_draw[p]) continue;
        const std::uint32_t* before = &receivers_[2 * p * F];
        const float* u = &unshot_[p * F * 3];
        for (std::size_t f = 0; f < F; ++f)
            if (before[f] == kNotCrossed && u[3 * f] + u[3 * f + 1] + u[3 * f + 2] > 0.0f) {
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
        std::uint32_t* before = &receivers_[2 * std::size_t(sources[s]) * F];
        const float* u = &unshot_[std::size_t(sources[s]) * F * 3];
        // only at the frames that need one (needing_receivers' rule, frame by frame), as a frame
        // solved alone draws them
        for (std::size_t f = 0; f < F; ++f)
            if (before[f] == kNotCrossed && u[3 * f] + u[3 * f + 1] + u[3 * f + 2] > 0.0f) before[f] = drawn[s * F + f];
    }
}

void MultipathCounters::close_chain() {
    if (rule_ == TransferRule::Jacobi) {  // the mirrors' share of the last bounce
        for (std::size_t i = 0; i < unshot_.size(); ++i) total_[i] += double(unshot_[i]);
        std::fill(unshot_.begin(), unshot_.end(), 0.0f);
        return;
    }
    bank_accumulated();
    // each frame on its own (a frame solved alone ends as it does among others): bounces in
    // double, carried[p][f][c] what patch p holds to send at this bounce
    const std::size_t F = std::size_t(frames_);
    std::vector<double> carried(unshot_.begin(), unshot_.end()), next(carried.size());
    std::vector<double> first(F, 0.0), held(F, 0.0), prev(F, 0.0);
    for (std::size_t p = 0; p < patches_; ++p)
        for (std::size_t f = 0; f < F; ++f)
            for (int c = 0; c < 3; ++c) first[f] += carried[(p * F + f) * 3 + std::size_t(c)];
    held = first;
    auto active = [&](std::size_t f) { return first[f] > 0.0 && held[f] > 1e-6 * first[f]; };
    constexpr int kMaxBounces = 256;
    for (int b = 0; b < kMaxBounces; ++b) {
        std::vector<char> live(F);
        bool any = false;
        for (std::size_t f = 0; f < F; ++f) any |= (live[f] = active(f)) != 0;
        if (!any) break;
        std::fill(next.begin(), next.end(), 0.0);
        for (std::size_t p = 0; p < patches_; ++p)
            for (std::size_t f = 0; f < F; ++f) {
                if (!live[f]) continue;
                const std::uint32_t j = completion_receiver(p, f);
                if (j == kNoReceiver) continue;  // the void
                const double* u = &carried[(p * F + f) * 3];
                double* v = &next[(std::size_t(j) * F + f) * 3];
                for (int c = 0; c < 3; ++c) v[c] += double(rho_at(j, f, c)) * u[c];
            }
        for (std::size_t f = 0; f < F; ++f)
            if (live[f]) {
                prev[f] = held[f];
                held[f] = 0.0;
            }
        for (std::size_t p = 0; p < patches_; ++p)
            for (std::size_t f = 0; f < F; ++f) {
                if (!live[f]) continue;
                const std::size_t i = (p * F + f) * 3;
                for (std::size_t c = 0; c < 3; ++c) {
                    total_[i + c] += next[i + c];
                    held[f] += next[i + c];
                    carried[i + c] = next[i + c];
                }
            }
    }
    // what further bounces would bring: the last bounce again and again at its frame's last ratio
    for (std::size_t f = 0; f < F; ++f) {
        const double r = prev[f] > 0.0 ? held[f] / prev[f] : 0.0;
        if (!active(f) || !(r > 0.0 && r < 1.0)) continue;
        for (std::size_t p = 0; p < patches_; ++p)
            for (std::size_t c = 0; c < 3; ++c) {
                const std::size_t i = (p * F + f) * 3 + c;
                total_[i] += carried[i] * r / (1.0 - r);
            }
    }
    std::fill(unshot_.begin(), unshot_.end(), 0.0f);
}

}  // namespace mflm
