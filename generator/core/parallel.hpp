// Internal: a parallel for over [0, n) on a few threads, for the stages whose items are
// independent (certificate facets, hole probes, merge groups).
#pragma once
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace empcc {

// fn(i) for i in [0, n), indices handed out one at a time; the first exception thrown by fn
// stops the hand-out and is rethrown here once every thread has finished.
template <class Fn>
void parallel(int threads, std::size_t n, const Fn& fn) {
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex mu;
    std::vector<std::thread> pool;
    for (int t = 0; t < (threads < 1 ? 1 : threads); ++t)
        pool.emplace_back([&] {
            for (std::size_t i; (i = next++) < n;) try {
                    fn(i);
                } catch (...) {
                    std::lock_guard<std::mutex> lk(mu);
                    if (!error) error = std::current_exception();
                    next = n;
                }
        });
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace empcc
