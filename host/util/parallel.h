// parallel.h — work split over threads, joined whatever happens.
#pragma once
#include <exception>
#include <thread>
#include <utility>
#include <vector>

namespace mflm {

// Runs work(t) for every t in [0, threads), t = 0 on the calling thread and the others on threads
// of their own; returns once all have ended, rethrowing the first exception any of them threw
// (also when a thread could not be started).
// `cancel()` is called when a thread cannot be started, before the started ones are joined: work
// that waits on other threads (a pipeline) is told to stop waiting.
template <class Work, class Cancel>
void run_on_threads(int threads, Work&& work, Cancel&& cancel) {
    std::vector<std::exception_ptr> failed(threads > 1 ? std::size_t(threads) : 1);
    auto guarded = [&](int t) {
        try {
            work(t);
        } catch (...) {
            failed[std::size_t(t)] = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    try {
        for (int t = 1; t < threads; ++t) pool.emplace_back(guarded, t);
    } catch (...) {
        cancel();
        for (auto& th : pool) th.join();
        throw;
    }
    guarded(0);
    for (auto& th : pool) th.join();
    for (const auto& e : failed)
        if (e) std::rethrow_exception(e);
}

template <class Work>
void run_on_threads(int threads, Work&& work) {
    run_on_threads(threads, std::forward<Work>(work), [] {});
}

}  // namespace mflm
