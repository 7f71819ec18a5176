// Wall time of the identification target of issue 4: 10 joints x 60 s at 1 kHz (a synthetic
// motor-side log through the realistic sensor model, tests/ident_synth.hpp, seed 5), identified
// with the default options, against baselines in the same run: one thread instead of two, and a
// single pass instead of the default two (noise re-estimation). Usage: bench_identify [--repeat N]
#include "bruce/identification/identify.hpp"
#include "ident_synth.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  int repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
  using namespace bruce::identification;
  const std::vector<bruce::test::SynthJoint> js = bruce::test::tenLegJoints();
  const MotorLog log = bruce::test::synthLog(js, 60.0, SensorOptions{}, 5);
  const auto nominal =
      bruce::model::loadPlantParams(std::string(BRUCE_SOURCE_DIR) + "/data/bruce/plant.yaml");
  struct Variant {
    const char* name;
    IdentifyOptions opt;
  };
  std::vector<Variant> variants(3);
  variants[0].name = "default (2 threads, 2 passes)";
  variants[1].name = "1 thread";
  variants[1].opt.threads = 1;
  variants[2].name = "single pass";
  variants[2].opt.two_pass = false;
  std::printf("10 joints x 60 s at 1 kHz (%ld samples per joint), min wall of %d runs\n",
              static_cast<long>(log.time.size()), repeat);
  std::printf("%-32s %10s %10s %12s %14s\n", "variant", "wall_s", "vs_default", "worst_K_err%",
              "all_converged");
  double base = 0;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    double best = 1e300, worst = 0;
    bool conv = true;
    for (int r = 0; r < repeat; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const IdentifyResult res = identify({log}, nominal, variants[v].opt);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      worst = 0;
      conv = true;
      for (std::size_t i = 0; i < res.joints.size(); ++i) {
        worst = std::max(worst, 100.0 * std::abs(res.joints[i].params[0].value / js[i].p.K - 1.0));
        conv = conv && res.joints[i].converged;
      }
    }
    if (v == 0) base = best;
    std::printf("%-32s %10.2f %9.2fx %12.3f %14s\n", variants[v].name, best, best / base, worst,
                conv ? "yes" : "no");
  }
  return 0;
}
