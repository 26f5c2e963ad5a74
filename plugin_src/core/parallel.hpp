// Threads for the compiled loops: a small pool of std::thread workers that runs numbered
// tasks, and loops over contiguous blocks of indices on top of it.
//
// Why std::thread and not OpenMP: the package builds with any C++17 compiler and no
// system package (Apple's clang has no OpenMP runtime), the thread count is a run-time
// argument of each call (set from Python, 1 inside a workflow job that runs beside
// others), and a process forked from one whose pool is running (Python's process pools)
// can start a fresh pool (reset_default_thread_pool) instead of inheriting an OpenMP
// runtime in an undefined state.
//
// Determinism: what a task computes depends on its index alone, never on the thread that
// runs it or on the number of threads; the loops of this project give every output
// element to exactly one task, which sums its terms in the order of the serial loop, so
// their results are bitwise the same for any thread count (no atomics on doubles, no
// partial sums combined in the order the tasks happened to finish).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace confsusp {

// Whether this thread is running a task of a pool (a loop inside a task runs serially).
inline bool& inside_parallel_task() {
    thread_local bool inside = false;
    return inside;
}

class ThreadPool {
  public:
    using Task = std::function<void(std::size_t)>;

    ThreadPool() = default;
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;
    ~ThreadPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_.store(true, std::memory_order_release);
        }
        wake_.notify_all();
        for (std::thread& w : workers_)
            w.join();
    }

    // Runs task(t) for every t in [0, n_tasks) on at most `threads` threads, the calling
    // thread among them, and returns when all have finished. Tasks are handed out in
    // increasing order to whichever thread is free. The first exception a task throws is
    // rethrown here once every task has run. Serial (in the calling thread) for one thread
    // or one task, inside a task, and while another thread uses the pool.
    void run(std::size_t n_tasks, int threads, const Task& task) {
        const std::size_t helpers =
            std::min(threads > 1 ? static_cast<std::size_t>(threads - 1) : std::size_t{0},
                     n_tasks > 0 ? n_tasks - 1 : std::size_t{0});
        std::unique_lock<std::mutex> region(region_, std::defer_lock);
        if (helpers == 0 || inside_parallel_task() || !region.try_lock()) {
            for (std::size_t t = 0; t < n_tasks; ++t)
                task(t);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            while (workers_.size() < helpers) {
                const std::size_t id = workers_.size();
                workers_.emplace_back([this, id] { work(id); });
            }
            task_ = &task;
            n_tasks_ = n_tasks;
            next_.store(0);
            helpers_.store(helpers, std::memory_order_relaxed);
            busy_.store(helpers, std::memory_order_relaxed);
            error_ = nullptr;
            // release: a helper that sees the new generation (spinning, without the
            // lock) also sees the task and the counters written above
            generation_.fetch_add(1, std::memory_order_release);
        }
        wake_.notify_all();
        inside_parallel_task() = true;
        drain();
        inside_parallel_task() = false;
        // the helpers usually finish within microseconds of the caller: spin briefly
        // before sleeping, since a condition-variable round trip costs more than that
        if (!spin_until([this] { return busy_.load(std::memory_order_acquire) == 0; })) {
            std::unique_lock<std::mutex> lock(mutex_);
            done_.wait(lock, [this] { return busy_.load(std::memory_order_acquire) == 0; });
        }
        task_ = nullptr;
        if (error_)
            std::rethrow_exception(error_);
    }

  private:
    void drain() {
        for (;;) {
            const std::size_t t = next_.fetch_add(1);
            if (t >= n_tasks_)
                return;
            try {
                (*task_)(t);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!error_)
                    error_ = std::current_exception();
            }
        }
    }

    // Spins (yielding) for up to about 100 microseconds until ready() holds.
    template <class Ready> static bool spin_until(Ready ready) {
        const auto start = std::chrono::steady_clock::now();
        for (unsigned k = 1;; ++k) {
            if (ready())
                return true;
            if (k % 64 == 0 &&
                std::chrono::steady_clock::now() - start > std::chrono::microseconds(100))
                return false;
            std::this_thread::yield();
        }
    }

    void work(std::size_t id) {
        inside_parallel_task() = true;
        std::uint64_t seen = 0;
        const auto has_work = [&] {
            return stop_.load(std::memory_order_acquire) ||
                   (generation_.load(std::memory_order_acquire) != seen &&
                    id < helpers_.load(std::memory_order_relaxed));
        };
        for (;;) {
            if (!spin_until(has_work)) {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, has_work);
            }
            if (stop_.load(std::memory_order_acquire))
                return;
            seen = generation_.load(std::memory_order_acquire);
            drain();
            if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
                // the caller may be asleep on done_: notify under the lock, so that the
                // wake-up cannot fall between its check and its wait
                std::lock_guard<std::mutex> lock(mutex_);
                done_.notify_one();
            }
        }
    }

    std::vector<std::thread> workers_;
    std::mutex region_; // one parallel loop at a time
    std::mutex mutex_;  // guards the fields below (next_ is atomic)
    std::condition_variable wake_, done_;
    const Task* task_ = nullptr;
    std::size_t n_tasks_ = 0;
    std::atomic<std::size_t> next_{0};
    std::atomic<std::size_t> helpers_{0}, busy_{0};
    std::atomic<std::uint64_t> generation_{0};
    std::exception_ptr error_;
    std::atomic<bool> stop_{false};
};

// The process's pool. It is never destroyed (its idle workers end with the process).
inline ThreadPool*& default_thread_pool_slot() {
    static ThreadPool* pool = new ThreadPool();
    return pool;
}
inline ThreadPool& default_thread_pool() {
    return *default_thread_pool_slot();
}

// For the child of a fork: the parent's workers do not exist there, and the pool's
// locks may have been held by them; the old pool is abandoned, not destroyed.
inline void reset_default_thread_pool() {
    default_thread_pool_slot() = new ThreadPool();
}

// Begin of part p when [0, n) is cut into `parts` contiguous parts of near-equal size.
inline std::size_t part_begin(std::size_t n, std::size_t parts, std::size_t p) {
    return n / parts * p + std::min(p, n % parts);
}

// task(t) for t in [0, n_tasks) on at most `threads` threads of the default pool.
template <class F> void parallel_tasks(std::size_t n_tasks, int threads, F&& task) {
    if (threads <= 1 || n_tasks <= 1) {
        for (std::size_t t = 0; t < n_tasks; ++t)
            task(t);
        return;
    }
    default_thread_pool().run(n_tasks, threads, ThreadPool::Task(std::ref(task)));
}

// Number of blocks parallel_for cuts n indices into: one for a single thread or fewer
// than 2 * grain indices, else about four per thread (so that a thread slowed down by
// other work on the machine leaves its share to the others), each at least grain long.
inline std::size_t parallel_blocks(std::size_t n, int threads, std::size_t grain) {
    if (threads <= 1 || n < 2 * std::max<std::size_t>(grain, 1))
        return 1;
    return std::min(4 * static_cast<std::size_t>(threads), n / std::max<std::size_t>(grain, 1));
}

// body(begin, end) on contiguous blocks that cover [0, n), on at most `threads` threads.
// The body must write what index k produces to places that belong to k alone.
template <class F> void parallel_for(std::size_t n, int threads, std::size_t grain, F&& body) {
    const std::size_t blocks = parallel_blocks(n, threads, grain);
    if (blocks == 1) {
        if (n > 0)
            body(std::size_t{0}, n);
        return;
    }
    parallel_tasks(blocks, threads, [&](std::size_t b) {
        body(part_begin(n, blocks, b), part_begin(n, blocks, b + 1));
    });
}

} // namespace confsusp
