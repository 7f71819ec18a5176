// Scenario (label "scenario", about a minute): what the slip-flagged violating windows of the PSC audit
// are (docs/psc.md section 10). The run of test_psc_slip_class.cpp (tank, 0.55 N s at 45 deg, a foot
// slides) again with `--audit-substeps 100`: the simulator steps at 10 us with the law's torques held
// over each 1 ms period and the audit integrates the truth's contact power sum v_k^T f_k (and the
// plant's own dissipation) over the sub-steps. The law books the contacts with the trapezoid at the
// ticks; the difference is the contacts' sub-tick exchange, which no law acting at the ticks sees.
// Claim tested: removing it leaves no violating window, while the run itself still has slip-class
// violations (so the residual there is the contacts', not energy the law put in).
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

using namespace bruce;

TEST(ScenarioPscSlipSubtick, TheSlipWindowsResidualIsTheContactsSubTickExchange) {
  const std::string dir = test::tempDir("slip_subtick");
  const auto r =
      test::run("verify --config " + test::standConfig() +
                " --formulation tank --settle 2 --pre 0.5 --window 0.5 --direction 45 --impulse 0.55"
                " --audit-substeps 100 --out " +
                dir + "/a");
  ASSERT_EQ(r.code, 1) << r.out;
  std::ifstream in(dir + "/a/summary.json");
  const nlohmann::json res = nlohmann::json::parse(in).at("result");
  const nlohmann::json& slip = res.at("outside_assumptions").at("slip");
  ASSERT_GT(slip.at("violations").get<long>(), 0) << res.at("verdict");
  EXPECT_EQ(res.at("violations").at("no_flag").get<long>(), 0);
  EXPECT_FALSE(res.at("inside_assumptions").at("violated").get<bool>());
  // The sub-tick part is of the size of the violations (1e-3 J) ...
  const double tol = res.at("tolerance").at("step_J").get<double>();
  EXPECT_GT(std::abs(slip.at("contact_energy_subtick_on_window_steps_J").get<double>()) +
                std::abs(slip.at("worst_window_rho_J").get<double>()),
            tol);
  // ... and without it no 20 ms window exceeds the tolerance.
  EXPECT_EQ(res.at("subtick").at("violations").get<long>(), 0) << res.at("subtick");
  EXPECT_LT(res.at("subtick").at("worst_window_rho_J").get<double>(), tol);
}
