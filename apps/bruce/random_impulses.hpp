#pragma once
// `bruce pipeline --impulse-pushes N`: the export's fall check over a push distribution - N pushes
// at random times (the player is not told) with random impulses, each the three trials of
// ilc::evaluatePush (no compensation, time-indexed, triggered) on the plant under test. The push
// direction and duration stay the config's (+x, 8 ms); the amplitude is impulse / duration.
// Seeded: the times from ilc::randomPushDelays(N, seed, push_min, push_max), the impulses from
// ilc::randomPushDelays(N, seed + 1, impulse_min, impulse_max) (the same uniform draw).
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/scenario/config.hpp"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bruce::app {

struct ImpulseCheckRequest {
  scenario::SimConfig cfg;  ///< the plant under test with the run's sensing (evaluate's)
  int pushes = 20;
  std::uint64_t seed = 1;
  double impulse_min = 0.1, impulse_max = 0.3;  ///< [N s]
  double push_min = 0.05, push_max = 0.55;      ///< [s] after the snapshot (evaluate's defaults)
};

struct ImpulseCheckRow {
  double delay = 0, impulse = 0;  ///< [s], [N s]
  double peak_baseline = 0, peak_triggered = 0, improvement_triggered = 0, improvement_time = 0;
  double settling_baseline = 0, settling_triggered = 0;  ///< [s], NaN: not settled
  bool fell_baseline = false, fell_time_indexed = false, fell_triggered = false, fired = false;
  long trigger_sample = 0;
};

struct ImpulseCheckOutcome {
  std::vector<ImpulseCheckRow> rows;
  int falls_baseline = 0, falls_compensated = 0;  ///< compensated: time-indexed or triggered
  double mean_improvement_triggered = 0, min_improvement_triggered = 0;
};

ImpulseCheckOutcome randomImpulses(const ImpulseCheckRequest& r, const ilc::CompensationExport& c);
nlohmann::json impulseCheckJson(const ImpulseCheckRequest& r, const ImpulseCheckOutcome& o);

}  // namespace bruce::app
