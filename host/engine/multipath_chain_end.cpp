// multipath_chain_end.cpp — the end of a chain of global lines (MultipathCounters::close_chain):
// the power each patch still holds unshot carried where its crossings send, through receivers
// drawn for the patches crossed once.
#include <algorithm>

#include "engine/multipath_transfer.h"
#include "util/error.h"
#include "util/parallel.h"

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
    run_on_threads(T, [&](int t) { close_frames(F * t / T, F * (t + 1) / T); });
    std::fill(unshot_.begin(), unshot_.end(), 0.0f);
}

void MultipathCounters::close_frames(int f0, int f1) {
    // One frame at a time, its column of the [patch][frame][rgb] tables gathered into arrays of
    // the patches (a frame's bounces then stay in a core's cache): bounces in double,
    // carried[p][c] what patch p holds to send at this bounce, total[p][c] the frame's banked
    // totals, added to in the order the tables were.
    const std::size_t F = std::size_t(frames_), P = patches_;
    std::vector<double> carried(3 * P), next(3 * P), total(3 * P);
    std::vector<float> rho(3 * P);
    std::vector<std::uint32_t> to(P);
    constexpr int kMaxBounces = 256;
    for (std::size_t f = std::size_t(f0); f < std::size_t(f1); ++f) {
        double first = 0.0;
        for (std::size_t p = 0; p < P; ++p) {
            const std::size_t i = (p * F + f) * 3;
            for (std::size_t c = 0; c < 3; ++c) {
                carried[3 * p + c] = double(unshot_[i + c]);
                total[3 * p + c] = total_[i + c];
                rho[3 * p + c] = rho_at(std::uint32_t(p), f, int(c));
                first += carried[3 * p + c];
            }
            to[p] = completion_receiver(p, f);
        }
        double held = first, prev = 0.0;
        auto active = [&] { return first > 0.0 && held > 1e-6 * first; };
        for (int b = 0; b < kMaxBounces && active(); ++b) {
            std::fill(next.begin(), next.end(), 0.0);
            for (std::size_t p = 0; p < P; ++p) {
                const std::uint32_t j = to[p];
                if (j == kNoReceiver) continue;  // the void
                const double* u = &carried[3 * p];
                double* v = &next[3 * std::size_t(j)];
                const float* r = &rho[3 * std::size_t(j)];
                for (int c = 0; c < 3; ++c) v[c] += double(r[c]) * u[c];
            }
            prev = held;
            held = 0.0;
            for (std::size_t i = 0; i < 3 * P; ++i) {
                total[i] += next[i];
                held += next[i];
            }
            std::swap(carried, next);
        }
        // what further bounces would bring: the last bounce again and again at the last ratio
        const double r = prev > 0.0 ? held / prev : 0.0;
        if (active() && r > 0.0 && r < 1.0)
            for (std::size_t i = 0; i < 3 * P; ++i) total[i] += carried[i] * r / (1.0 - r);
        for (std::size_t p = 0; p < P; ++p)
            for (std::size_t c = 0; c < 3; ++c) total_[(p * F + f) * 3 + c] = total[3 * p + c];
    }
}

}  // namespace mflm
