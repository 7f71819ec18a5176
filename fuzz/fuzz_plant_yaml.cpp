// libFuzzer harness: the plant.yaml reader (model/plant_params).
#include "bruce/model/plant_params.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bruce::fuzz::writeScratch("plant.yaml", data, size);
  bruce::fuzz::expectInputErrorOnly([&] { (void)bruce::model::loadPlantParams(path); });
  return 0;
}
