// `bruce verify --compensation` (CF-IL-CIC under PSC, docs/psc.md section 8) on small synthetic exports
// written with the export's own writer (ilc/compensation_file.hpp):
// - a zero compensation gives, row for row, the audit of the plain run with the same setup (the run
//   without the compensation code is the reference);
// - with a compensation playing, the balance still closes with E_comp as its own term, and the summary's
//   E_comp, steps driving V up and the energy through the motors equal the sums of verify.csv's columns;
// - bad input exits 2 and writes nothing.
#include "bruce/common/atomic_file.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "ilc_fixtures.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace bruce;

namespace {

/// A short export: 1 s settle, 0.2 s warm-up, push 0.05 s later, 0.3 s window + 0.1 s tail.
std::string writeExport(const std::string& dir, double fx) {
  std::filesystem::create_directories(dir);
  ilc::CompensationExport c = test::minimalExport(Eigen::MatrixXd::Constant(300, 3, 0.0));
  c.u.col(0).setConstant(fx);
  c.trial = {1.0, 0.2, 0.05, 0.3, 0.1};
  c.config = test::standConfig();
  c.rtol = 1e-4;
  c.model_hash = "fnv1a64:0000000000000000";
  c.version = "test";
  ilc::writeCompensation(dir, c);
  return dir;
}

std::vector<std::vector<std::string>> csvRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

nlohmann::json summary(const std::string& dir) {
  return nlohmann::json::parse(readFile(dir + "/summary.json"));
}

}  // namespace

TEST(VerifyCompensation, ZeroCompensationIsThePlainAudit) {
  const std::string dir = test::tempDir("verify_comp_zero");
  const std::string exp = writeExport(dir + "/export", 0.0);
  const auto a = test::run("verify --compensation " + exp + " --playback time-indexed --out " + dir + "/a");
  ASSERT_LE(a.code, 1) << a.out;
  const auto b = test::run("verify --config " + test::standConfig() +
                           " --rtol 1e-4 --settle 1 --pre 0.25 --window 0.4 --out " + dir + "/b");
  ASSERT_LE(b.code, 1) << b.out;
  const auto ra = csvRows(dir + "/a/verify.csv"), rb = csvRows(dir + "/b/verify.csv");
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_GT(ra.size(), 300u);
  EXPECT_EQ(ra[0].size(), rb[0].size() + 3);  // p_comp, e_comp, comp_drives_V_up
  for (std::size_t i = 0; i < ra.size(); ++i)
    for (std::size_t k = 0; k < rb[i].size(); ++k)
      ASSERT_EQ(ra[i][k], rb[i][k]) << "row " << i << " col " << k;
  const auto j = summary(dir + "/a");
  EXPECT_EQ(j["compensation"]["E_comp_J"].get<double>(), 0.0);
  EXPECT_EQ(j["compensation"]["steps_driving_V_up"].get<long>(), 0);
}

TEST(VerifyCompensation, TheBalanceClosesWithTheCompensationsTerm) {
  const std::string dir = test::tempDir("verify_comp_play");
  const std::string exp = writeExport(dir + "/export", 3.0);
  for (const char* form : {"min_norm", "tank"}) {
    const std::string out = dir + "/" + form;
    const auto r = test::run("verify --compensation " + exp + " --formulation " + form + " --out " + out);
    ASSERT_LE(r.code, 1) << r.out;
    const auto j = summary(out);
    const auto& c = j["compensation"];
    const auto& bal = j["result"]["energy_balance"];
    EXPECT_NE(c["E_comp_through_motors_J"].get<double>(), 0.0) << form;
    // The telescoped balance holds with E_comp (and E_tank) as terms: rounding only.
    EXPECT_LT(std::abs(bal["closure_J"].get<double>()), 1e-12) << form;
    EXPECT_EQ(bal["E_comp"].get<double>(), c["E_comp_J"].get<double>());
    // The summary's figures are the sums of the per-step columns.
    const auto rows = csvRows(out + "/verify.csv");
    const std::size_t n = rows[0].size();
    ASSERT_EQ(rows[0][n - 1], "comp_drives_V_up");
    double e_comp = 0, injected = 0;
    long up = 0;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      const double e = std::stod(rows[i][n - 2]);
      e_comp += e;
      if (rows[i][n - 1] == "1") {
        ++up;
        injected += e;
        EXPECT_GT(e, 0.0);
      }
    }
    EXPECT_EQ(up, c["steps_driving_V_up"].get<long>()) << form;
    // verify.csv prints 12 significant digits.
    EXPECT_NEAR(e_comp, c["E_comp_J"].get<double>(), 1e-9 * (1 + std::abs(e_comp))) << form;
    EXPECT_NEAR(injected, c["E_comp_injected_J"].get<double>(), 1e-9 * (1 + injected)) << form;
    EXPECT_GT(up, 0) << form;  // a 3 N push of the CoM does work on the robot
    EXPECT_TRUE(j["improvement"]["with_psc"].contains("improvement_triggered"));
  }
}

TEST(VerifyCompensation, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = test::tempDir("verify_comp_bad");
  std::filesystem::create_directories(dir + "/empty");
  auto r = test::run("verify --compensation " + dir + "/empty --out " + dir + "/o1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("compensation.json"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o1"));
  r = test::run("verify --config " + test::standConfig() + " --playback triggered --out " + dir + "/o2");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--playback"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o2"));
  const std::string exp = writeExport(dir + "/export", 1.0);
  r = test::run("verify --compensation " + exp + " --sweep --out " + dir + "/o3");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o3"));
}
