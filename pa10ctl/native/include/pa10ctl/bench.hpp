// pa10ctl native core: the bench timers. The CPU time of this thread per call of f, n calls back
// to back (pa10ctl bench: each step and the Pinocchio calls of that step, its floor).

#pragma once

#include <ctime>

namespace pa10ctl {

// --- bench: the Pinocchio calls of each step, back to back, and the step itself -----------

// CPU time of this thread [us] per call of f, n calls back to back: other jobs on a shared
// machine do not count (the step and its floor are measured the same way)
inline double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}
template <typename F>
inline double time_us(int n, F&& f) {
  f();  // warm up (first-touch of the work arrays)
  const double t0 = thread_cpu_us();
  for (int i = 0; i < n; ++i) f();
  return (thread_cpu_us() - t0) / n;
}

}  // namespace pa10ctl
