// libFuzzer harness: URDF text -> Plant (urdfdom parse, the structure and inertia checks, the
// Simbody build). The plant parameters are fixed (data/bruce/plant.yaml when BRUCE_FUZZ_PLANT names
// it, else the defaults), so the URDF is the only fuzzed input.
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "fuzz_support.hpp"

#include <cstdlib>

namespace {
const bruce::model::PlantParams& params() {
  static const bruce::model::PlantParams p = [] {
    const char* f = std::getenv("BRUCE_FUZZ_PLANT");
    return f && *f ? bruce::model::loadPlantParams(f) : bruce::model::PlantParams{};
  }();
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bruce::fuzz::writeScratch("robot.urdf", data, size);
  bruce::fuzz::expectInputErrorOnly([&] { bruce::model::Plant plant(path, params()); });
  return 0;
}
