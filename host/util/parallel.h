// parallel.h — work split over threads, joined whatever happens.
#pragma once
#include <algorithm>
#include <atomic>
#include <exception>
#include <future>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "util/cpus.h"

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

// Runs work() on a thread of its own while the caller goes on; the future's get() returns its
// result or rethrows what it threw (and its destruction waits for it). No thread to be had: work
// runs when get() is called.
template <class Work>
auto run_beside(Work work) -> std::future<decltype(work())> {
    try {
        return std::async(std::launch::async, work);
    } catch (const std::system_error&) {
        return std::async(std::launch::deferred, std::move(work));
    }
}

// The threads for `items` items: `asked` (0: every core), no more than there are items.
inline int threads_for(int asked, int items) {
    const int t = asked > 0 ? asked : usable_cpus();
    return std::max(1, std::min(t, items));
}

// Items [0, n) shared out to `threads` threads, each taking the next item not yet taken: thread t
// calls make(t) once (its buffers) and then the callable it returns on every item it takes;
// done(k) is called, one thread at a time, as the k-th item finishes (progress). An item that
// throws stops the others taking more, and the first exception is rethrown.
template <class Make, class Done>
void run_items_on_threads(int n, int threads, Make&& make, Done&& done) {
    std::atomic<int> next{0};
    int finished = 0;
    std::mutex m;
    run_on_threads(threads, [&](int t) {
        auto item = make(t);
        for (int i = next++; i < n; i = next++) try {
            item(i);
            std::lock_guard<std::mutex> lock(m);
            done(++finished);
        } catch (...) {
            next = n;
            throw;
        }
    });
}

}  // namespace mflm
