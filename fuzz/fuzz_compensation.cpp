// libFuzzer harness: the compensation export reader (compensation.json + compensation.csv).
// One input holds both files: the JSON, then a line "----csv----", then the CSV (seeds are made
// that way by scripts/fuzz.sh); an input without the marker is all JSON and has no CSV.
#include "bruce/ilc/compensation_file.hpp"
#include "fuzz_support.hpp"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char kMarker[] = "\n----csv----\n";
  const std::size_t mlen = sizeof kMarker - 1;
  std::size_t split = size;
  for (std::size_t i = 0; i + mlen <= size; ++i)
    if (std::memcmp(data + i, kMarker, mlen) == 0) {
      split = i;
      break;
    }
  const std::string dir = bruce::fuzz::scratchDir();
  bruce::fuzz::writeScratch("compensation.json", data, split);
  const std::size_t csv_at = split == size ? size : split + mlen;
  const std::string csv = dir + "/compensation.csv";
  if (split == size)
    std::remove(csv.c_str());
  else
    bruce::fuzz::writeScratch("compensation.csv", data + csv_at, size - csv_at);
  bruce::fuzz::expectInputErrorOnly([&] {
    const auto c = bruce::ilc::readCompensation(dir);
    if (c.u.cols() != 3 || c.u.rows() < 1 || !c.u.allFinite() || !(c.dt > 0)) std::abort();
  });
  return 0;
}
