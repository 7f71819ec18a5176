// Scenario (label "scenario"): pushes as they come (issue 16 item 5). Train the default export on
// the bundled plant (one push: 0.2 N s along +x), add the push adaptation (`bruce adapt`), and play
// it by its trigger on 3 impulses (0.1, 0.2, 0.3 N s) x 16 directions on the truth (`bruce
// push-grid`): the played compensation never makes a CoM peak (along or across the push) worse than
// no compensation beyond the stated tolerance (2 % of the push's own CoM peak), nothing falls, and the
// mean improvement along the push is at least 10 %. The unadapted export fails the same check
// (a side push plays the x series): the property is the adaptation's, not the grid's.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace {
nlohmann::json readJson(const std::string& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(ScenarioPushGrid, AdaptedPlayerNeverWorseOverThePushDistribution) {
  const std::string d = bruce::test::tempDir("push_grid");
  const std::string s = bruce::test::source("");
  const std::string cfg =
      " --config " + s + "data/configs/stand_push.yaml --plant " + s + "data/bruce/plant.yaml";
  bruce::test::Result r =
      bruce::test::run("train --rtol 1e-5 --iterations 20" + cfg + " --out " + d + "/train");
  ASSERT_EQ(r.code, 0) << r.out;
  r = bruce::test::run("adapt --compensation " + d + "/train --out " + d + "/adapted");
  ASSERT_EQ(r.code, 0) << r.out;
  r = bruce::test::run("push-grid --compensation " + d + "/adapted" + cfg + " --out " + d + "/grid");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json g = readJson(d + "/grid/summary.json");
  EXPECT_EQ(g["cases"].size(), 48u);
  EXPECT_EQ(g["cases_fell"].get<int>(), 0) << r.out;
  EXPECT_EQ(g["cases_com_worse_on_some_axis"].get<int>(), 0) << r.out;
  EXPECT_GE(g["mean_improvement_along"].get<double>(), 0.10) << r.out;
  EXPECT_TRUE(g["pass"].get<bool>()) << r.out;
  // The training push itself (0.2 N s, 0 deg) still plays and still improves by the paper's figure,
  // and `evaluate` (its own trials, x error) finds the same triggered improvement for the adapted
  // export (the grid's amplitude is 0.2 / 0.008 N, the config's 25 N: equal to rounding).
  r = bruce::test::run("evaluate --compensation " + d + "/adapted --skip-model" + cfg + " --out " + d +
                       "/eval");
  ASSERT_EQ(r.code, 0) << r.out;
  const double ev = readJson(d + "/eval/summary.json")["truth"]["improvement_triggered"].get<double>();
  int found = 0;
  for (const auto& c : g["cases"])
    if (c["impulse_Ns"].get<double>() == 0.2 && c["direction_deg"].get<double>() == 0.0) {
      ++found;
      EXPECT_TRUE(c["played"].get<bool>());
      EXPECT_GE(c["improvement_along"].get<double>(), 0.1685) << r.out;
      EXPECT_NEAR(c["improvement_along"].get<double>(), ev, 1e-3);
    }
  EXPECT_EQ(found, 1);
  // The same grid with the version-1 export: the side pushes make the across error worse.
  r = bruce::test::run("push-grid --compensation " + d + "/train --impulses 0.2 --directions 4" + cfg +
                       " --out " + d + "/grid_v1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_GT(readJson(d + "/grid_v1/summary.json")["cases_com_worse_on_some_axis"].get<int>(), 0) << r.out;
}
