// multipath_transfer.cpp — the per-line update of the global multi-path method (Sbert et al.),
// one independent solution per frame.
#include "engine/multipath_transfer.h"

#include <algorithm>
#include <cstring>

#include "util/error.h"

namespace mflm {

MultipathCounters::MultipathCounters(std::size_t patches, int frames, std::vector<float> exit,
                                     std::vector<float> reflectance, FrameVarying varying)
    : patches_(patches), frames_(frames), exit_(std::move(exit)), rho_(std::move(reflectance)),
      unshot_(patches * std::size_t(frames) * 3, 0.0f),
      acc_(patches * std::size_t(frames) * 3, 0.0f),
      prefetching_(3 * unshot_.size() * sizeof(float) > kPrefetchAbove),
      total_(patches * std::size_t(frames) * 3, 0.0),
      receivers_(patches * std::size_t(frames), kNotCrossed),
      settled_(std::make_unique<std::atomic<std::uint32_t>[]>(patches)) {
    MFLM_CHECK(patches < kVoidCode, patches << " patches");
    count_settled();
    MFLM_CHECK(exit_.size() == 3 * patches && rho_.size() == 3 * patches,
               exit_.size() << " exit, " << rho_.size() << " reflectance values for " << patches);
    if (!varying.row.empty()) {
        MFLM_CHECK(varying.row.size() == patches, varying.row.size() << " rows for " << patches);
        std::size_t rows = 0;
        for (std::int32_t r : varying.row) rows = std::max(rows, std::size_t(r + 1));
        const std::size_t n = rows * std::size_t(frames) * 3;
        MFLM_CHECK(varying.reflectance.size() == n && varying.exit.size() == n && varying.crossing_scale.size() == n / 3,
                   varying.reflectance.size() << " reflectance, " << varying.exit.size() << " exit, "
                                              << varying.crossing_scale.size() << " scales for " << rows);
        row_ = std::move(varying.row);
        rho_rows_ = std::move(varying.reflectance);
        exit_rows_ = std::move(varying.exit);
        scale_rows_ = std::move(varying.crossing_scale);
        for (std::size_t p = 0; p < patches; ++p)  // (their constant exit is not used)
            if (row_[p] >= 0) std::fill_n(exit_.begin() + std::ptrdiff_t(3 * p), 3, 0.0f);
        add_varying_exit();
    }
}

void MultipathCounters::add_varying_exit() {
    if (std::none_of(exit_rows_.begin(), exit_rows_.end(), [](float e) { return e != 0.0f; })) return;
    const std::size_t stride = std::size_t(frames_) * 3;
    if (shot_exit_.empty()) shot_exit_.assign(acc_.size(), 0.0f);
    for (std::size_t p = 0; p < patches_; ++p) {
        if (row_[p] < 0) continue;
        const float* e = exit_rows_.data() + std::size_t(row_[p]) * stride;
        float* q = shot_exit_.data() + p * stride;
        for (std::size_t k = 0; k < stride; ++k) q[k] += e[k];
    }
    note_uniform_shot_rows();
}

void MultipathCounters::note_uniform_shot_rows() {
    shot_uniform_.clear();
    shot_value_.clear();
    if (shot_exit_.empty()) return;
    const std::size_t stride = std::size_t(frames_) * 3;
    shot_uniform_.assign(patches_, 1);
    shot_value_.resize(3 * patches_);
    for (std::size_t p = 0; p < patches_; ++p) {
        const float* q = shot_exit_.data() + p * stride;
        std::copy_n(q, 3, shot_value_.begin() + std::ptrdiff_t(3 * p));
        // (to the bit: the sweep's (e + q) + u is then the same number either way)
        for (std::size_t k = 3; k < stride && shot_uniform_[p]; ++k)
            shot_uniform_[p] = std::memcmp(q + k, q + k % 3, sizeof(float)) == 0;
    }
}

void MultipathCounters::restart(std::vector<float> exit, std::vector<float> varying_exit) {
    MFLM_CHECK(exit.size() == exit_.size(), exit.size() << " exit values for " << patches_);
    MFLM_CHECK(varying_exit.size() == exit_rows_.size(),
               varying_exit.size() << " varying exit values for " << exit_rows_.size());
    exit_ = std::move(exit);
    std::fill(unshot_.begin(), unshot_.end(), 0.0f);
    std::fill(acc_.begin(), acc_.end(), 0.0f);
    std::fill(total_.begin(), total_.end(), 0.0);
    std::fill(receivers_.begin(), receivers_.end(), kNotCrossed);
    count_settled();
    shot_exit_.clear();
    note_uniform_shot_rows();
    deposit_.clear();
    deposit_per_crossing_.clear();
    clear_mirror_deposits();
    deposited_ = false;
    emitting_ = true;
    crossings_.clear();
    counting_ = true;
    if (!row_.empty()) {
        for (std::size_t p = 0; p < patches_; ++p)
            if (row_[p] >= 0) std::fill_n(exit_.begin() + std::ptrdiff_t(3 * p), 3, 0.0f);
        exit_rows_ = std::move(varying_exit);
        add_varying_exit();
    }
}

void MultipathCounters::set_rule(TransferRule rule) {
    rule_ = rule;
    if (rule_ == TransferRule::Jacobi && counting_ && crossings_.empty())
        crossings_.assign(patches_ * std::size_t(frames_), 0.0f);
}

void MultipathCounters::check_receivers(const std::vector<std::uint32_t>& r) const {
    if (r.size() != receivers_.size())
        throw InputError("the saved transfer counters do not fit this scene");
    for (std::uint32_t code : r)
        if (code != kNotCrossed && (code > (kAgainBit | kVoidCode) ||
                                    (receiver_of(code) != kNoReceiver && receiver_of(code) >= patches_)))
            throw InputError("the saved transfer counters do not fit this scene");
}

void MultipathCounters::restore(State s) {
    const std::size_t n = patches_ * std::size_t(frames_) * 3;
    if (s.unshot.size() != n || s.accumulated.size() != n ||
        (!s.shot_exit.empty() && s.shot_exit.size() != n))
        throw InputError("the saved transfer counters do not fit this scene");
    if (s.total.size() != n) throw InputError("the saved transfer counters do not fit this scene");
    check_receivers(s.receivers);
    receivers_ = std::move(s.receivers);
    count_settled();
    unshot_ = std::move(s.unshot);
    acc_ = std::move(s.accumulated);
    shot_exit_ = std::move(s.shot_exit);
    total_ = std::move(s.total);
    note_uniform_shot_rows();
}

void MultipathCounters::count_settled() {
    const std::size_t F = std::size_t(frames_);
    for (std::size_t p = 0; p < patches_; ++p)
        settled_[p].store(std::uint32_t(std::count_if(receivers_.begin() + std::ptrdiff_t(p * F),
                                                      receivers_.begin() + std::ptrdiff_t((p + 1) * F), crossed_again)),
                          std::memory_order_relaxed);
}

void MultipathCounters::accumulated_frames(int f0, int f1, double* out) const {
    const std::size_t per_frame = 3 * patches_;
    for (std::size_t p = 0; p < patches_; ++p)
        for (std::size_t f = std::size_t(f0); f < std::size_t(f1); ++f) {
            double* o = out + (f - std::size_t(f0)) * per_frame + 3 * p;
            for (int c = 0; c < 3; ++c) o[c] = double(accumulated(p, int(f), c));
        }
}

MultipathCounters::State MultipathCounters::state() const {
    // (between the first shot's deposits and end_deposits the uniform rows are not in total_)
    MFLM_CHECK(!deposited_, "a state asked for between the first shot's deposits and their end");
    return {unshot_, acc_, shot_exit_, total_, receivers_};
}

void MultipathCounters::apply(const Send* sends, std::size_t n, int fa, int fb,
                              std::vector<float>& scratch) {
    if (n == 0 || fb <= fa) return;
    if (rule_ == TransferRule::Jacobi) {
        apply_jacobi(sends, n, fa, fb);
        return;
    }
    // One frame (independent solves, frames with their own visibility list) and the few-frame
    // solves have their sweeps unrolled: a loop over a run-time width costs about as much per
    // send as the memory it touches (bench_transfer's figures: docs/benchmarks.md).
    // (animated materials and deforming meshes take the general sweeps: the others keep their loops)
    if (!row_.empty()) {
        apply_sweeps<0, true>(sends, n, fa, std::size_t(fb - fa) * 3, scratch);
        return;
    }
    switch (fb - fa) {
    case 1: apply_sweeps<3, false>(sends, n, fa, 3, scratch); break;
    case 2: apply_sweeps<6, false>(sends, n, fa, 6, scratch); break;
    case 4: apply_sweeps<12, false>(sends, n, fa, 12, scratch); break;
    default: apply_sweeps<0, false>(sends, n, fa, std::size_t(fb - fa) * 3, scratch);
    }
}

template <std::size_t W, bool kVarying>
void MultipathCounters::apply_sweeps(const Send* sends, std::size_t n, int fa, std::size_t w_run,
                                     std::vector<float>& scratch) {
    const std::size_t w = W > 0 ? W : w_run;
    const std::size_t stride = std::size_t(frames_) * 3;
    const std::size_t off = std::size_t(fa) * 3;
    if (scratch.size() < n * w) scratch.resize(n * w);
    float* T = scratch.data();
    // 1. every crossing sends from the counters as they were before this line
    for (std::size_t s = 0; s < n; ++s) {
        const std::size_t i = sends[s].from;
        const float e0 = exit_[3 * i], e1 = exit_[3 * i + 1], e2 = exit_[3 * i + 2];
        float* __restrict t = T + s * w;
        const float* __restrict u = unshot_.data() + i * stride + off;
        if (shot_exit_.empty()) {
            for (std::size_t x = 0; x < w; x += 3) {
                t[x] = e0 + u[x];
                t[x + 1] = e1 + u[x + 1];
                t[x + 2] = e2 + u[x + 2];
            }
        } else if (shot_uniform_[i]) {  // one value at every frame: its row is not read
            const float* v = shot_value_.data() + 3 * i;
            const float s0 = e0 + v[0], s1 = e1 + v[1], s2 = e2 + v[2];
            for (std::size_t x = 0; x < w; x += 3) {
                t[x] = s0 + u[x];
                t[x + 1] = s1 + u[x + 1];
                t[x + 2] = s2 + u[x + 2];
            }
        } else {
            const float* __restrict q = shot_exit_.data() + i * stride + off;
            for (std::size_t x = 0; x < w; x += 3) {
                t[x] = (e0 + q[x]) + u[x];
                t[x + 1] = (e1 + q[x + 1]) + u[x + 1];
                t[x + 2] = (e2 + q[x + 2]) + u[x + 2];
            }
        }
    }
    for (std::size_t s = 0; s < n; ++s) {
        float* __restrict u = unshot_.data() + std::size_t(sends[s].from) * stride + off;
        for (std::size_t x = 0; x < w; ++x) u[x] = 0.0f;
    }
    // 2. then delivered: received or lost (a mirror receiver only accumulates)
    const std::size_t nf = w / 3;
    for (std::size_t s = 0; s < n; ++s) {
        std::uint32_t j = sends[s].to;
        std::atomic<std::uint32_t>& settled = settled_[sends[s].from];
        if ((!(j & kMirrorBit) || j == kNoReceiver) &&  // where the sender's power went
            settled.load(std::memory_order_relaxed) != std::uint32_t(frames_)) {
            std::uint32_t* __restrict first = receivers_.data() + std::size_t(sends[s].from) * std::size_t(frames_) +
                                              std::size_t(fa);
            const std::uint32_t code = receiver_code(j);
            std::uint32_t again = 0;
            for (std::size_t x = 0; x < nf; ++x) {  // (written twice a chain, then only read)
                const std::uint32_t v = first[x];
                if (v == kNotCrossed) first[x] = code;
                else if (!(v & kAgainBit)) {
                    first[x] = v | kAgainBit;
                    ++again;
                }
            }
            if (again) settled.fetch_add(again, std::memory_order_relaxed);
        }
        if (j == kNoReceiver) continue;
        const bool mirror = (j & kMirrorBit) != 0;
        j &= ~kMirrorBit;
        const float* __restrict t = T + s * w;
        float* __restrict a = acc_.data() + std::size_t(j) * stride + off;
        if (const float* __restrict r = kVarying ? rho_row(j, off) : nullptr) {  // an animated material
            float* __restrict u = mirror ? nullptr : unshot_.data() + std::size_t(j) * stride + off;
            for (std::size_t x = 0; x < w; ++x) {
                const float p = r[x] * t[x];
                a[x] += p;
                if (u) u[x] += p;
            }
            continue;
        }
        const float r0 = rho_[3 * j], r1 = rho_[3 * j + 1], r2 = rho_[3 * j + 2];
        if (mirror) {
            for (std::size_t x = 0; x < w; x += 3) {
                a[x] += r0 * t[x];
                a[x + 1] += r1 * t[x + 1];
                a[x + 2] += r2 * t[x + 2];
            }
            continue;
        }
        float* __restrict u = unshot_.data() + std::size_t(j) * stride + off;
        for (std::size_t x = 0; x < w; x += 3) {
            const float p0 = r0 * t[x], p1 = r1 * t[x + 1], p2 = r2 * t[x + 2];
            u[x] += p0;
            u[x + 1] += p1;
            u[x + 2] += p2;
            a[x] += p0;
            a[x + 1] += p1;
            a[x + 2] += p2;
        }
    }
}

namespace {
// the cache lines of floats [p, p + n)
inline void prefetch_row(const float* p, std::size_t n, int write) {
    const std::uintptr_t e = reinterpret_cast<std::uintptr_t>(p + n);
    for (std::uintptr_t c = reinterpret_cast<std::uintptr_t>(p) & ~std::uintptr_t(63); c < e; c += 64) {
        if (write) __builtin_prefetch(reinterpret_cast<const void*>(c), 1, 3);
        else __builtin_prefetch(reinterpret_cast<const void*>(c), 0, 3);
    }
}
}  // namespace

void MultipathCounters::prefetch(const Send* sends, std::size_t n, int fa, int fb) const {
    if (!prefetching_ || fb <= fa || rule_ != TransferRule::MultiPath) return;
    const std::size_t w = std::size_t(fb - fa) * 3;
    const std::size_t stride = std::size_t(frames_) * 3;
    const std::size_t off = std::size_t(fa) * 3;
    const bool shot = !shot_exit_.empty() && emitting_;
    for (std::size_t s = 0; s < n; ++s) {
        const std::size_t i = std::size_t(sends[s].from) * stride + off;
        prefetch_row(unshot_.data() + i, w, 1);
        if (shot && !shot_uniform_[sends[s].from]) prefetch_row(shot_exit_.data() + i, w, 0);
        std::uint32_t j = sends[s].to;
        if (j == kNoReceiver) continue;
        const std::size_t r = std::size_t(j & ~kMirrorBit) * stride + off;
        if (!(j & kMirrorBit)) prefetch_row(unshot_.data() + r, w, 1);
        prefetch_row(acc_.data() + r, w, 1);
    }
}

// One bounce: every crossing carries this iteration's source; nothing is carried over, so the
// order of the line's sends does not matter.
void MultipathCounters::apply_jacobi(const Send* sends, std::size_t n, int fa, int fb) {
    const std::size_t w = std::size_t(fb - fa) * 3;
    const std::size_t stride = std::size_t(frames_) * 3;
    const std::size_t off = std::size_t(fa) * 3;
    const bool shot = !shot_exit_.empty();
    if (counting_) {
        // (allocated by set_rule: threads owning other frames count into it at the same time)
        MFLM_CHECK(!crossings_.empty(), "Jacobi crossings counted before set_rule");
        for (std::size_t s = 0; s < n; ++s) {
            // a mirror send repeats its sender's crossing
            if (sends[s].to != kNoReceiver && (sends[s].to & kMirrorBit)) continue;
            float* c = crossings_.data() + std::size_t(sends[s].from) * std::size_t(frames_);
            for (int f = fa; f < fb; ++f) c[f] += 1.0f;
        }
    }
    for (std::size_t s = 0; s < n; ++s) {
        const std::uint32_t i = sends[s].from;
        if (sends[s].to == kNoReceiver) continue;
        const std::uint32_t j = sends[s].to & ~kMirrorBit;
        const float e0 = exit_[3 * i], e1 = exit_[3 * i + 1], e2 = exit_[3 * i + 2];
        const float* __restrict q = shot ? shot_exit_.data() + std::size_t(i) * stride + off : nullptr;
        // a mirror's share is kept apart (in unshot_, unused by this rule): it joins the total
        // but is never the source of a further bounce
        float* __restrict a = ((sends[s].to & kMirrorBit) ? unshot_ : acc_).data() +
                              std::size_t(j) * stride + off;
        if (const float* __restrict r = rho_row(j, off)) {  // an animated material: per frame
            for (std::size_t x = 0; x < w; x += 3)
                for (std::size_t c = 0; c < 3; ++c)
                    a[x + c] += r[x + c] * (shot ? exit_[3 * i + c] + q[x + c] : exit_[3 * i + c]);
            continue;
        }
        const float r0 = rho_[3 * j], r1 = rho_[3 * j + 1], r2 = rho_[3 * j + 2];
        for (std::size_t x = 0; x < w; x += 3) {
            const float t0 = shot ? e0 + q[x] : e0, t1 = shot ? e1 + q[x + 1] : e1,
                        t2 = shot ? e2 + q[x + 2] : e2;
            a[x] += r0 * t0;
            a[x + 1] += r1 * t1;
            a[x + 2] += r2 * t2;
        }
    }
}

double MultipathCounters::next_iteration(const std::vector<float>& per_crossing,
                                         bool spend_emission) {
    if (shot_exit_.empty()) shot_exit_.assign(acc_.size(), 0.0f);
    double received = 0.0;
    const bool counted = spend_emission && !crossings_.empty();
    for (std::size_t p = 0; p < patches_; ++p)
        for (std::size_t k = 0; k < std::size_t(frames_) * 3; ++k) {
            const std::size_t i = p * std::size_t(frames_) * 3 + k;
            received += double(acc_[i]);
            total_[i] += double(acc_[i]) + double(unshot_[i]);
            unshot_[i] = 0.0f;
            if (counted) {
                const float n = crossings_[p * std::size_t(frames_) + k / 3];
                shot_exit_[i] = n > 0.0f ? acc_[i] / n : 0.0f;  // uncrossed: it cannot be sent
            } else {
                shot_exit_[i] = acc_[i] * (per_crossing[p] * crossing_scale(p, k / 3));
            }
            acc_[i] = 0.0f;
        }
    if (spend_emission) {
        std::fill(exit_.begin(), exit_.end(), 0.0f);
        counting_ = false;
    } else if (!row_.empty()) {
        add_varying_exit();  // (the animated emitters' exit is still to be carried)
    }
    note_uniform_shot_rows();
    return received;
}

void MultipathCounters::stop_emission() {
    if (!emitting_) return;
    emitting_ = false;
    std::fill(exit_.begin(), exit_.end(), 0.0f);
    std::fill(shot_exit_.begin(), shot_exit_.end(), 0.0f);
    note_uniform_shot_rows();
}

void MultipathCounters::bank_accumulated() { bank_accumulated(0, frames_); }

void MultipathCounters::bank_accumulated(int fa, int fb) {
    if (rule_ != TransferRule::MultiPath || fb <= fa) return;
    const std::size_t stride = std::size_t(frames_) * 3, w = std::size_t(fb - fa) * 3;
    for (std::size_t p = 0; p < patches_; ++p) {
        float* __restrict a = acc_.data() + p * stride + std::size_t(fa) * 3;
        double* __restrict t = total_.data() + p * stride + std::size_t(fa) * 3;
        for (std::size_t x = 0; x < w; ++x) {
            t[x] += double(a[x]);
            a[x] = 0.0f;
        }
    }
}

}  // namespace mflm
