// Work on several independent items on up to one thread per core.
#ifndef ISC_UTIL_PARALLEL_H
#define ISC_UTIL_PARALLEL_H

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace isc::detail {

// Calls f(k) once for every k in 0..n-1, on the calling thread and up to
// min(hardware_concurrency(), max_workers) - 1 helpers (fewer when threads
// cannot be started: the others then do their share). Returns, per k, what
// f(k) threw, or null.
template <class F>
std::vector<std::exception_ptr> for_each_parallel(size_t n, const F& f, size_t max_workers = SIZE_MAX) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  const auto work = [&] {
    for (size_t k; (k = next.fetch_add(1)) < n;) {
      try {
        f(k);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  const size_t workers =
      std::min<size_t>({n, std::max<size_t>(1, max_workers), std::max(1u, std::thread::hardware_concurrency())});
  std::vector<std::thread> helpers;
  helpers.reserve(workers);
  for (size_t w = 1; w < workers; ++w) {
    try {
      helpers.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // no more threads: this one does the rest
    }
  }
  work();
  for (std::thread& t : helpers) t.join();
  return errors;
}

// How many of n jobs of up to `each` bytes each can run at once in
// `available` bytes: at least 1 (one at a time always runs), at most n.
inline size_t workers_within_memory(size_t n, uint64_t each, uint64_t available) {
  const uint64_t fit = each ? available / each : UINT64_MAX;
  return size_t(std::max<uint64_t>(1, std::min<uint64_t>(fit, n)));
}

}  // namespace isc::detail

#endif
