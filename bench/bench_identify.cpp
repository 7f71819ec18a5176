// Wall time of the identification target of issues 4 and 15: 10 joints x 60 s at 1 kHz, identified
// with the default options, against baselines in the same run: one thread instead of two, a
// single pass instead of the default two (noise re-estimation) and, with --friction auto, the sharp
// and Stribeck fits warm-started from the smooth one (IdentifyOptions::warm_start) instead of each
// law from its own start, and the law chosen on first-pass fits (select_on_subsample, opt-in)
// instead of every law fitted on the whole log.
// The log: by default a synthetic motor-side log through the realistic sensor model
// (tests/ident_synth.hpp, seed 5); with --log a recorded one (e.g. `bruce record -e hanging
// --duration 60 --seed 101`), with --truth its truth plant for the K errors.
// Usage: bench_identify [--repeat N] [--friction smooth|sharp|stribeck|auto] [--log CSV --truth YAML]
//        [--only default,warm,1thread,single,subsel]
#include "bruce/identification/identify.hpp"
#include "ident_synth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace bruce::identification;
  int repeat = 3;
  std::string friction = "smooth", log_path, truth_path, only;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--friction")) friction = argv[i + 1];
    if (!std::strcmp(argv[i], "--log")) log_path = argv[i + 1];
    if (!std::strcmp(argv[i], "--truth")) truth_path = argv[i + 1];
    if (!std::strcmp(argv[i], "--only")) only = argv[i + 1];
  }
  FrictionLaw law = FrictionLaw::Smooth;
  if (friction == "sharp") law = FrictionLaw::Sharp;
  if (friction == "stribeck") law = FrictionLaw::Stribeck;
  if (friction == "auto") law = FrictionLaw::Auto;
  const auto nominal =
      bruce::model::loadPlantParams(std::string(BRUCE_SOURCE_DIR) + "/data/bruce/plant.yaml");
  std::vector<std::pair<std::string, double>> truth_k;  // joint, K
  MotorLog log;
  if (log_path.empty()) {
    const std::vector<bruce::test::SynthJoint> js = bruce::test::tenLegJoints();
    log = bruce::test::synthLog(js, 60.0, SensorOptions{}, 5);
    for (const auto& j : js) truth_k.emplace_back(j.name, j.p.K);
  } else {
    log = readMotorLog(log_path);
    if (!truth_path.empty())
      for (const auto& j : bruce::model::loadPlantParams(truth_path).joints)
        truth_k.emplace_back(j.name, j.stiffness);
  }
  struct Variant {
    const char* key;
    const char* name;
    IdentifyOptions opt;
  };
  std::vector<Variant> variants(5);
  variants[0] = {"default", "default (2 threads, 2 passes)", {}};
  variants[1] = {"warm", "warm start (auto)", {}};
  variants[1].opt.warm_start = true;
  variants[2] = {"1thread", "1 thread", {}};
  variants[2].opt.threads = 1;
  variants[3] = {"single", "single pass", {}};
  variants[3].opt.two_pass = false;
  variants[4] = {"subsel", "law chosen on first-pass fits (auto)", {}};
  variants[4].opt.select_on_subsample = true;
  for (auto& v : variants) v.opt.friction = law;
  std::printf("%zu joints x %.1f s (%ld samples per joint), friction %s, min wall of %d runs\n",
              log.joints.size(), log.time.size() > 1 ? log.time(log.time.size() - 1) - log.time(0) : 0.0,
              static_cast<long>(log.time.size()), friction.c_str(), repeat);
  std::printf("%-32s %10s %10s %10s %12s %14s\n", "variant", "wall_s", "cpu_s", "vs_default", "worst_K_err%",
              "all_converged");
  double base = 0;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if ((v == 1 || v == 4) && law != FrictionLaw::Auto) continue;
    if (!only.empty() && only.find(variants[v].key) == std::string::npos) continue;
    double best = 1e300, cpu = 0, worst = 0;
    bool conv = true;
    for (int r = 0; r < repeat; ++r) {
      const std::clock_t c0 = std::clock();
      const auto t0 = std::chrono::steady_clock::now();
      const IdentifyResult res = identify({log}, nominal, variants[v].opt);
      const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (w < best) best = w, cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      worst = 0;
      conv = true;
      for (const JointResult& jr : res.joints) {
        for (const auto& [name, k] : truth_k)
          if (name == jr.joint && jr.converged)
            worst = std::max(worst, 100.0 * std::abs(jr.params[0].value / k - 1.0));
        conv = conv && jr.converged;
      }
    }
    if (base == 0) base = best;
    std::printf("%-32s %10.2f %10.2f %9.2fx %12.3f %14s\n", variants[v].name, best, cpu, best / base, worst,
                conv ? "yes" : "no");
  }
  return 0;
}
