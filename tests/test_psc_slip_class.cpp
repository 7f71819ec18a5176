// The audit's class "outside the law's assumptions: slip" (scenario/audit.hpp, docs/psc.md section 10):
// on a run where a foot slides and touches down (PSC with the tank, 0.55 N s at 45 deg, the largest-impulse
// bisection's setup), the counts and energies in summary.json are recomputed here from verify.csv's rows (the
// per-step rho and flags, not the audit's window bookkeeping), and an energy injected where no contact
// slides is a violation inside the assumptions: the class does not absorb what happens outside it.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace bruce;

namespace {

struct Row {
  double t = 0, rho = 0;
  bool slip = false, violation = false;
};

std::vector<Row> readRows(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const std::size_t it = col("t[s]"), irho = col("rho[J]"), islip = col("slip"), iv = col("violation");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) f.push_back(c);
    Row r;
    r.t = std::stod(f.at(it));
    r.rho = std::stod(f.at(irho));
    r.slip = f.at(islip) == "1";
    r.violation = f.at(iv) == "1";
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json readJson(const std::string& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

const std::string kSlidingRun =
    "verify --config " + test::standConfig() +
    " --formulation tank --settle 2 --pre 0.5 --window 0.5 --direction 45 --impulse 0.55";

}  // namespace

TEST(PscSlipClass, CountsAndEnergiesAreTheRowsOwn) {
  const std::string dir = test::tempDir("slip_class");
  const auto r = test::run(kSlidingRun + " --out " + dir + "/a");
  ASSERT_EQ(r.code, 1) << r.out;  // violated: the strict verdict still counts every window
  const nlohmann::json res = readJson(dir + "/a/summary.json").at("result");
  const std::vector<Row> rows = readRows(dir + "/a/verify.csv");
  const int window = 20;  // 20 ms at 1 kHz (summary: the verdict's "20-step residual")
  const double tol_step = res.at("tolerance").at("step_J").get<double>();
  const double tol_trial = res.at("tolerance").at("trial_J").get<double>();
  long slip_class = 0, inside = 0, slip_steps = 0, window_steps = 0;
  double rho_slip = 0, R_inside = 0, max_R_inside = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    bool slid = false;
    for (std::size_t j = k + 1 > window ? k + 1 - window : 0; j <= k; ++j) slid = slid || rows[j].slip;
    if (rows[k].violation) (slid ? slip_class : inside) += 1;
    if (rows[k].slip) ++slip_steps;
    if (slid) {
      ++window_steps;
      rho_slip += rows[k].rho;
    } else {
      R_inside += rows[k].rho;
      max_R_inside = std::max(max_R_inside, R_inside);
    }
  }
  ASSERT_GT(slip_class, 0) << "the run must hold violating windows with a sliding contact";
  const nlohmann::json& slip = res.at("outside_assumptions").at("slip");
  EXPECT_EQ(slip.at("violations").get<long>(), slip_class);
  EXPECT_EQ(slip.at("steps").get<long>(), slip_steps);
  EXPECT_EQ(slip.at("window_steps").get<long>(), window_steps);
  EXPECT_EQ(res.at("flag_steps").at("slip").get<long>(), slip_steps);
  // verify.csv holds 12 significant digits per value: the sums agree to that.
  EXPECT_NEAR(slip.at("rho_on_window_steps_J").get<double>(), rho_slip, 1e-12 * rows.size());
  const nlohmann::json& in = res.at("inside_assumptions");
  EXPECT_EQ(in.at("violations").get<long>(), inside);
  EXPECT_NEAR(in.at("max_R_model_on_steps_outside_the_windows_J").get<double>(), max_R_inside,
              1e-12 * rows.size());
  EXPECT_EQ(in.at("trial_violated_on_steps_outside_the_windows").get<bool>(), max_R_inside > tol_trial);
  EXPECT_EQ(in.at("violated").get<bool>(), inside > 0);
  // Every window of the class exceeds the tolerance; the largest is its worst.
  EXPECT_GT(slip.at("worst_window_rho_J").get<double>(), tol_step);
  // Nothing is dropped: the strict count is the sum of the two classes, and both are in the verdict.
  EXPECT_EQ(slip_class + inside, res.at("violations").at("slip").get<long>() + inside);
  const std::string verdict = res.at("verdict").get<std::string>();
  EXPECT_EQ(verdict.rfind("violated: " + std::to_string(slip_class + inside) + " of", 0), 0u) << verdict;
  EXPECT_NE(verdict.find("outside the law's assumptions: slip, " + std::to_string(slip_class)),
            std::string::npos)
      << verdict;
  EXPECT_NE(verdict.find("inside the assumptions: "), std::string::npos) << verdict;
}

TEST(PscSlipClass, AnInjectionWhereNoContactSlidesIsInsideTheAssumptions) {
  const std::string dir = test::tempDir("slip_inject");
  // 10 mJ (30 times the step tolerance of 0.34 mJ) 0.1 s after the push, where no foot slides yet.
  const auto r = test::run(kSlidingRun + " --inject 0.01 --inject-time 0.1 --out " + dir + "/b");
  ASSERT_EQ(r.code, 1) << r.out;
  const nlohmann::json res = readJson(dir + "/b/summary.json").at("result");
  const std::vector<Row> rows = readRows(dir + "/b/verify.csv");
  const double t_inject = 2.5 + 0.1;  // settle + pre + inject-time
  bool slip_near = false;
  for (const Row& row : rows)
    if (row.slip && row.t > t_inject - 0.03 && row.t < t_inject + 0.03) slip_near = true;
  ASSERT_FALSE(slip_near) << "the injection must fall where no contact slides";
  const nlohmann::json& in = res.at("inside_assumptions");
  EXPECT_TRUE(in.at("violated").get<bool>());
  EXPECT_GE(in.at("violations").get<long>(), 20);  // the 20 steps of the window holding it
  EXPECT_GT(res.at("outside_assumptions").at("slip").at("violations").get<long>(), 0);
  EXPECT_NE(res.at("verdict").get<std::string>().find("inside the assumptions: violated"), std::string::npos);
}
