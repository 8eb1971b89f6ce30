#pragma once
// Work spread over threads: a fixed number of workers, each taking the next item from a shared
// counter until none is left, so that the items' results depend on the items alone and never on
// how many workers ran or in which order they finished.

#include <atomic>
#include <cstddef>
#include <functional>

namespace meshgrasp {

/// The number of workers for `items` items: `jobs` when positive, else every core; at most one
/// per item and at least one.
int ResolveJobs(int jobs, std::size_t items);

/// Runs `worker` on `jobs` threads (on the calling thread alone when jobs is 1). Each worker
/// builds its own state (a renderer, a physics world) and takes items until it is done or `stop`
/// is set. The first exception a worker throws sets `stop`, so that the others end after the
/// item at hand, and is rethrown here once all have ended.
void RunWorkers(int jobs, std::atomic<bool>& stop, const std::function<void()>& worker);

}  // namespace meshgrasp
