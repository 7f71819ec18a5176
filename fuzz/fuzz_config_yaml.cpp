// libFuzzer harness: the run-configuration YAML reader.
#include "bruce/scenario/config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bruce::fuzz::writeScratch("config.yaml", data, size);
  bruce::fuzz::expectInputErrorOnly([&] { (void)bruce::scenario::loadSimConfig(path); });
  return 0;
}
