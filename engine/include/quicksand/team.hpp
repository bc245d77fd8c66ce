// The step's parallel regions, without OpenMP when the team is one thread.
// An OpenMP region of one thread still costs about a microsecond, and so
// does a barrier in it (libgomp wakes and waits with futex system calls,
// slow under a hypervisor): for a 3 600-sphere step on one thread, with what
// the calls disturb, about 7 % of the step.
#pragma once
#include <omp.h>

#include <cstddef>

namespace qs {

// Whether the next parallel region would have a single thread.
inline bool single_thread_team() { return omp_get_max_threads() == 1; }

// body(threads, tid) on every thread of a team, or on the calling thread
// alone (threads = 1, tid = 0) when the team would be one thread.
template <class Body>
void on_each_thread(Body&& body) {
  if (single_thread_team()) {
    body(std::size_t{1}, std::size_t{0});
    return;
  }
#pragma omp parallel
  body(static_cast<std::size_t>(omp_get_num_threads()), static_cast<std::size_t>(omp_get_thread_num()));
}

// A barrier of the team on_each_thread runs (none for one thread). Every
// thread of the team must reach it.
inline void team_barrier(std::size_t threads) {
  if (threads > 1) {
#pragma omp barrier
  }
}

}  // namespace qs
