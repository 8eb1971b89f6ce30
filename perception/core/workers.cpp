#include "perception/core/workers.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace meshgrasp {

int ResolveJobs(int jobs, std::size_t items) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int wanted = jobs > 0 ? jobs : cores;
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(wanted, items)));
}

void RunWorkers(int jobs, std::atomic<bool>& stop, const std::function<void()>& worker) {
  std::mutex mutex;
  std::exception_ptr error;
  const auto guarded = [&] {
    try {
      worker();
    } catch (...) {
      stop = true;  // the others finish the item at hand and end
      const std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
  };
  if (jobs <= 1) {
    guarded();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(static_cast<std::size_t>(jobs));
    for (int j = 0; j < jobs; ++j) threads.emplace_back(guarded);
    for (std::thread& thread : threads) thread.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace meshgrasp
