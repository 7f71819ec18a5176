// Inputs the fuzzers (fuzz/, scripts/fuzz.sh) found or that guard a past finding, replayed through
// the same reader calls as the harnesses: each must be answered with an InputError or accepted,
// never a crash or another exception. Files: tests/data/fuzz/<harness>/<case>, where <harness> is
// log_csv, plant_yaml, config_yaml, compensation (JSON, then a line "----csv----", then the CSV)
// or urdf_plant.
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "bruce/identification/log_table.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& p) { return bruce::readFile(p.string()); }

// One replay: write the case where the reader expects it, call the reader.
using Replay = std::function<void(const std::string& dir, const std::string& data)>;

const std::map<std::string, Replay>& replays() {
  static const std::map<std::string, Replay> r = {
      {"log_csv",
       [](const std::string& dir, const std::string& data) {
         std::ofstream(dir + "/log.csv", std::ios::binary) << data;
         (void)bruce::identification::readLogCsv(dir + "/log.csv");
       }},
      {"plant_yaml",
       [](const std::string& dir, const std::string& data) {
         std::ofstream(dir + "/plant.yaml", std::ios::binary) << data;
         (void)bruce::model::loadPlantParams(dir + "/plant.yaml");
       }},
      {"config_yaml",
       [](const std::string& dir, const std::string& data) {
         std::ofstream(dir + "/config.yaml", std::ios::binary) << data;
         (void)bruce::scenario::loadSimConfig(dir + "/config.yaml");
       }},
      {"compensation",
       [](const std::string& dir, const std::string& data) {
         const std::string marker = "\n----csv----\n";
         const auto at = data.find(marker);
         std::ofstream(dir + "/compensation.json", std::ios::binary) << data.substr(0, at);
         fs::remove(dir + "/compensation.csv");
         if (at != std::string::npos)
           std::ofstream(dir + "/compensation.csv", std::ios::binary) << data.substr(at + marker.size());
         (void)bruce::ilc::readCompensation(dir);
       }},
      {"urdf_plant",
       [](const std::string& dir, const std::string& data) {
         std::ofstream(dir + "/robot.urdf", std::ios::binary) << data;
         bruce::model::Plant plant(dir + "/robot.urdf",
                                   bruce::model::loadPlantParams(bruce::test::plantYaml()));
       }},
  };
  return r;
}

}  // namespace

TEST(FuzzRegressions, EveryStoredCaseGetsInputErrorOrIsAccepted) {
  const fs::path root = bruce::test::source("tests/data/fuzz");
  ASSERT_TRUE(fs::is_directory(root));
  const std::string dir = bruce::test::tempDir("fuzz_regressions");
  int cases = 0;
  for (const auto& [harness, replay] : replays()) {
    if (!fs::is_directory(root / harness)) continue;
    for (const auto& e : fs::directory_iterator(root / harness)) {
      ++cases;
      const std::string data = readText(e.path());
      try {
        replay(dir, data);
      } catch (const bruce::InputError&) {
        // the promised answer to bad input
      } catch (const std::exception& ex) {
        ADD_FAILURE() << e.path() << ": not an InputError: " << ex.what();
      }
    }
  }
  EXPECT_GT(cases, 0);
}
