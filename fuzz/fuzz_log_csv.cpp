// libFuzzer harness: the motor-log CSV reader (identification/log_table).
#include "bruce/identification/log_table.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bruce::fuzz::writeScratch("log.csv", data, size);
  bruce::fuzz::expectInputErrorOnly([&] {
    const auto t = bruce::identification::readLogCsv(path);
    // What the reader promises for an accepted log: a rectangular table of finite values.
    if (t.data.cols() != static_cast<Eigen::Index>(t.names.size()) || t.data.rows() < 2 ||
        !t.data.allFinite())
      std::abort();
  });
  return 0;
}
