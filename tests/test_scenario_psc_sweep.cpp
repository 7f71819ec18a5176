// Scenario (about 1 min on 2 cores): `bruce verify --sweep`. The law uses the controller's K but
// not its D or J, so D and J mismatch leave the audit bit-identical to the exact model, while a K
// error raises the unexplained residual; results do not depend on the number of threads.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>

namespace {
std::map<std::string, nlohmann::json> casesOf(const std::string& dir) {
  std::ifstream f(dir + "/sweep.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  std::map<std::string, nlohmann::json> m;
  for (const auto& c : j["cases"]) m[c["case"].get<std::string>()] = c;
  return m;
}
}  // namespace

TEST(ScenarioPscSweep, MismatchClassesAndThreadIndependence) {
  const std::string dir = bruce::test::tempDir("psc_sweep");
  const std::string base = "verify --sweep --config " + bruce::test::standConfig();
  auto r = bruce::test::run(base + " --jobs 2 --out " + dir + "/two");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.out;
  r = bruce::test::run(base + " --jobs 1 --out " + dir + "/one");
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.out;
  auto two = casesOf(dir + "/two"), one = casesOf(dir + "/one");
  ASSERT_EQ(two.size(), one.size());
  for (auto& [name, c] : two) {
    EXPECT_EQ(c["max_R_model_J"], one[name]["max_R_model_J"]) << name;
    EXPECT_EQ(c["steps"], one[name]["steps"]) << name;
  }
  const auto exact = two.at("0.200 N s")["max_R_model_J"].get<double>();
  for (const char* m : {"D x 0.90", "D x 1.50", "J x 0.90", "J x 1.50"})
    EXPECT_EQ(two.at(m)["max_R_model_J"].get<double>(), exact) << m;
  const double k11 = two.at("K x 1.10")["max_R_model_J"].get<double>();
  const double k12 = two.at("K x 1.20")["max_R_model_J"].get<double>();
  const double k15 = two.at("K x 1.50")["max_R_model_J"].get<double>();
  EXPECT_GT(k11, exact);
  EXPECT_GT(k12, k11);
  EXPECT_GT(k15, k12);
}
