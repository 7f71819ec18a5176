#pragma once
// The machine a benchmark ran on, for its report: CPU model, CPUs this process may use, load
// average and the UTC time (BENCHMARKS.md records them beside every figure); the thread's CPU time.
#include <sched.h>

#include <ctime>
#include <fstream>
#include <string>
#include <thread>

namespace bruce::bench {

inline std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        std::string s = line.substr(colon + 1);
        s.erase(0, s.find_first_not_of(" \t"));
        return s;
      }
    }
  }
  return "unknown";
}

/// CPUs this process may run on (what nproc prints).
inline int nproc() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::thread::hardware_concurrency());
}

inline std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? std::string("unknown") : a + " " + b + " " + c;
}

inline std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// This thread's CPU time [s]. On a machine shared with other processes the wall time of a
/// single-threaded loop includes the time slices the others got; this does not (on an idle machine
/// the two agree), so a real-time factor over it is the load-robust figure beside the wall one.
inline double threadCpuTime() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace bruce::bench
