// multipath_deposits.cpp — the first shot's power into the counters (MultipathCounters::deposit,
// deposit_mirror, end_deposits): summed in double until the shot ends, then the reflected part
// becomes the exit the global lines carry.
#include <algorithm>

#include "engine/multipath_transfer.h"

namespace mflm {

void MultipathCounters::deposit_mirror(std::uint32_t j, int fa, int fb, glm::vec3 phi) {
    if (fb <= fa) return;
    if (rho_row(j, 0) && fb - fa > 1) {  // an animated material: frame by frame
        for (int f = fa; f < fb; ++f) deposit_mirror(j, f, f + 1, phi);
        return;
    }
    const double p0 = double(rho_at(j, std::size_t(fa), 0) * phi.x), p1 = double(rho_at(j, std::size_t(fa), 1) * phi.y),
                 p2 = double(rho_at(j, std::size_t(fa), 2) * phi.z);
    if (p0 == 0.0 && p1 == 0.0 && p2 == 0.0) return;
    // a row for each patch that is ever a mirror, made at its first deposit: few patches are
    const std::size_t stride = std::size_t(frames_) * 3;
    if (mirror_rows_.empty()) mirror_rows_.assign(patches_, -1);
    if (mirror_rows_[j] < 0) {
        mirror_rows_[j] = static_cast<std::int32_t>(mirror_deposit_.size() / stride);
        // (grown by doubling, never past the dense table's size: every patch a mirror)
        if (mirror_deposit_.capacity() < mirror_deposit_.size() + stride)
            mirror_deposit_.reserve(std::min(patches_ * stride, std::max(2 * mirror_deposit_.size(), 64 * stride)));
        mirror_deposit_.resize(mirror_deposit_.size() + stride, 0.0);
    }
    double* a = mirror_deposit_.data() + std::size_t(mirror_rows_[j]) * stride + std::size_t(fa) * 3;
    for (int f = fa; f < fb; ++f, a += 3) {
        a[0] += p0;
        a[1] += p1;
        a[2] += p2;
    }
}

void MultipathCounters::deposit(std::uint32_t j, int fa, int fb, glm::vec3 phi,
                                float per_crossing) {
    if (fb <= fa) return;
    if (rho_row(j, 0) && fb - fa > 1) {  // an animated material: frame by frame
        for (int f = fa; f < fb; ++f) deposit(j, f, f + 1, phi, per_crossing);
        return;
    }
    const double p0 = double(rho_at(j, std::size_t(fa), 0) * phi.x), p1 = double(rho_at(j, std::size_t(fa), 1) * phi.y),
                 p2 = double(rho_at(j, std::size_t(fa), 2) * phi.z);
    if (p0 == 0.0 && p1 == 0.0 && p2 == 0.0) return;
    // the multi-path rule sums into total_: the first shot opens a chain
    std::vector<double>& into = rule_ == TransferRule::MultiPath ? total_ : deposit_;
    if (!deposited_) {
        if (rule_ != TransferRule::MultiPath) deposit_.assign(acc_.size(), 0.0);
        deposit_per_crossing_.assign(patches_, 0.0f);
        deposit_rows_.assign(patches_, kRowUntouched);
        uniform_deposit_.assign(3 * patches_, 0.0);
        deposited_ = true;
    }
    deposit_per_crossing_[j] = per_crossing;
    const std::size_t stride = std::size_t(frames_) * 3;
    double* row = into.data() + std::size_t(j) * stride;
    std::uint8_t& state = deposit_rows_[j];
    // A receiver whose row is zero and whose deposits so far all span every frame holds the same
    // sum at each frame: it is kept once, in the same order of additions, until a deposit over
    // fewer frames (or end_deposits) writes it to every frame -- the same bits, one frame's work.
    if (state == kRowUntouched)
        state = std::all_of(row, row + stride, [](double v) { return v == 0.0; }) ? kRowUniform : kRowPerFrame;
    if (state == kRowUniform) {
        double* u = uniform_deposit_.data() + 3 * std::size_t(j);
        if (fa == 0 && fb == frames_) {
            u[0] += p0;
            u[1] += p1;
            u[2] += p2;
            return;
        }
        for (std::size_t k = 0; k < stride; ++k) row[k] = u[k % 3];
        state = kRowPerFrame;
    }
    double* a = row + std::size_t(fa) * 3;
    for (int f = fa; f < fb; ++f, a += 3) {
        a[0] += p0;
        a[1] += p1;
        a[2] += p2;
    }
}

void MultipathCounters::end_deposits() {
    if (deposited_) {
        if (shot_exit_.empty()) shot_exit_.assign(acc_.size(), 0.0f);
        const std::size_t stride = std::size_t(frames_) * 3;
        const bool multipath = rule_ == TransferRule::MultiPath;
        std::vector<double>& into = multipath ? total_ : deposit_;
        for (std::size_t p = 0; p < patches_; ++p)
            if (deposit_rows_[p] == kRowUniform)
                for (std::size_t k = 0; k < stride; ++k) into[p * stride + k] = uniform_deposit_[3 * p + k % 3];
        deposit_rows_.clear();
        deposit_rows_.shrink_to_fit();
        uniform_deposit_.clear();
        uniform_deposit_.shrink_to_fit();
        for (std::size_t p = 0; p < patches_; ++p)
            for (std::size_t k = 0; k < stride; ++k) {
                const std::size_t i = p * stride + k;
                // the multi-path rule has it banked already; Jacobi's next_iteration takes it
                // from acc_
                const double d = multipath ? total_[i] : deposit_[i];
                shot_exit_[i] += static_cast<float>(d * double(deposit_per_crossing_[p] * crossing_scale(p, k / 3)));
                if (!multipath) acc_[i] += static_cast<float>(d);
            }
        deposit_.clear();
        deposit_.shrink_to_fit();
        deposit_per_crossing_.clear();
        deposited_ = false;
        note_uniform_shot_rows();
    }
    if (!mirror_rows_.empty()) {  // accumulated only: a mirror never sends
        const std::size_t stride = std::size_t(frames_) * 3;
        for (std::size_t p = 0; p < patches_; ++p) {
            if (mirror_rows_[p] < 0) continue;
            double* t = total_.data() + p * stride;
            const double* m = mirror_deposit_.data() + std::size_t(mirror_rows_[p]) * stride;
            for (std::size_t k = 0; k < stride; ++k) t[k] += m[k];
        }
    }
    clear_mirror_deposits();
}

void MultipathCounters::clear_mirror_deposits() {
    mirror_deposit_.clear();
    mirror_deposit_.shrink_to_fit();
    mirror_rows_.clear();
}

}  // namespace mflm
