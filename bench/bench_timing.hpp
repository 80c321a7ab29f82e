// bench/bench_timing.hpp: the per-tick timer of the C++ bench programs (tick_bench.cpp,
// robot_tick_bench.cpp): TSC stamps (lfence; rdtsc ... rdtscp; lfence) calibrated against
// std::chrono::steady_clock, percentiles of the samples, the timer's own cost, CPU pinning.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define BENCH_TSC 1
#else
#define BENCH_TSC 0
#endif
#if defined(__linux__)
#include <sched.h>
#endif

namespace bench_timing {

using Clock = std::chrono::steady_clock;

template <class V>
inline void clobber(V& v) {
  asm volatile("" : "+m"(v) : : "memory");
}
template <class V>
inline void use(const V& v) {
  asm volatile("" : : "m"(v) : "memory");
}

#if BENCH_TSC
inline unsigned long long stamp_begin() {
  _mm_lfence();
  const unsigned long long t = __rdtsc();
  _mm_lfence();
  return t;
}
inline unsigned long long stamp_end() {
  unsigned aux;
  const unsigned long long t = __rdtscp(&aux);
  _mm_lfence();
  return t;
}
#else
inline unsigned long long stamp_begin() {
  return (unsigned long long)std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}
inline unsigned long long stamp_end() { return stamp_begin(); }
#endif

/// Stamps per nanosecond (1 without a TSC).
inline double calibrate() {
#if BENCH_TSC
  double best = 0.0;
  std::vector<double> r;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = Clock::now();
    const unsigned long long c0 = stamp_begin();
    while (Clock::now() - t0 < std::chrono::milliseconds(40)) {
    }
    const unsigned long long c1 = stamp_end();
    const auto t1 = Clock::now();
    r.push_back(double(c1 - c0) / double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
  }
  std::sort(r.begin(), r.end());
  best = r[r.size() / 2];
  return best;
#else
  return 1.0;
#endif
}

struct Stats {
  double p50 = 0, p90 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
  long long samples = 0;
};

inline Stats stats_of(std::vector<unsigned>& cycles, double per_ns) {
  Stats s;
  s.samples = (long long)cycles.size();
  if (cycles.empty()) return s;
  std::sort(cycles.begin(), cycles.end());
  auto at = [&](double q) {
    const size_t i = std::min(cycles.size() - 1, size_t(q * double(cycles.size() - 1) + 0.5));
    return double(cycles[i]) / per_ns;
  };
  s.p50 = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  s.p999 = at(0.999);
  s.max = double(cycles.back()) / per_ns;
  double sum = 0;
  for (unsigned c : cycles) sum += double(c);
  s.mean = sum / double(cycles.size()) / per_ns;
  return s;
}

inline std::string json_stats(const Stats& s) {
  char b[320];
  std::snprintf(b, sizeof b,
                "{\"p50\": %.1f, \"p90\": %.1f, \"p99\": %.1f, \"p999\": %.1f, \"max\": %.1f, \"mean\": %.1f, "
                "\"samples\": %lld",
                s.p50, s.p90, s.p99, s.p999, s.max, s.mean, s.samples);
  return b;
}

inline Stats bench_timer(long long samples, double per_ns) {
  std::vector<unsigned> cycles;
  cycles.reserve(size_t(samples));
  int dummy = 0;
  for (long long k = 0; k < samples; ++k) {
    const unsigned long long t0 = stamp_begin();
    clobber(dummy);
    const unsigned long long t1 = stamp_end();
    cycles.push_back(unsigned(t1 - t0));
  }
  return stats_of(cycles, per_ns);
}

/// Pins the process to the last CPU it may run on (no migrations inside the timed loops); that
/// CPU, or -1.
inline int pin_to_last_cpu() {
  int cpu = -1;
#if defined(__linux__)
  {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) {
      for (int i = CPU_SETSIZE - 1; i >= 0; --i)
        if (CPU_ISSET(i, &set)) {
          cpu = i;
          break;
        }
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(cpu, &one);
      if (sched_setaffinity(0, sizeof one, &one) != 0) cpu = -1;
    }
  }
#endif
  return cpu;
}

}  // namespace bench_timing
