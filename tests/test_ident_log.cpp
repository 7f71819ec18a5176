// Identification logs: the schema checks (docs/logs.md) and a recorder round trip.
#include "bruce/identification/identify.hpp"
#include "bruce/identification/motor_log.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/model/plant_params.hpp"
#include "ident_synth.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

using namespace bruce::identification;

namespace {

std::string dir() {
  static const std::string d = bruce::test::tempDir("ident_log");
  return d;
}
std::string write(const std::string& name, const std::string& text) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const bruce::InputError& e) {
    return e.what();
  }
  return "(no error)";
}
#define EXPECT_HAS(s, sub) EXPECT_NE(std::string(s).find(sub), std::string::npos) << (s)

const char* kHeader = "time[s],theta_knee[rad],dtheta_knee[rad/s],tau_knee[N m],q_knee[rad],dq_knee[rad/s]\n";

}  // namespace

TEST(IdentLog, ReadsAGoodLog) {
  const std::string p =
      write("good.csv", std::string("# onboard_filter: 0.1\n# seed: 4\n") + kHeader +
                            "0,0.1,0,0.5,0.1,0\n0.001,0.1,0,0.5,0.1,0\n0.002,0.1,0,0.5,0.1,0\n");
  const MotorLog log = readMotorLog(p);
  ASSERT_EQ(log.joints.size(), 1u);
  EXPECT_EQ(log.joints[0].name, "knee");
  EXPECT_TRUE(log.joints[0].has_link);
  EXPECT_DOUBLE_EQ(log.filter_alpha, 0.1);
  EXPECT_EQ(log.meta.at("seed"), "4");
  EXPECT_NEAR(log.dt, 1e-3, 1e-12);
  // Link columns are optional (BRUCE measures at the motors).
  const MotorLog m = readMotorLog(write(
      "motoronly.csv", "time[s],theta_knee[rad],dtheta_knee[rad/s],tau_knee[N m]\n0,0,0,0\n0.001,0,0,0\n"));
  EXPECT_FALSE(m.joints[0].has_link);
}

TEST(IdentLog, RefusesMalformedLogs) {
  std::string e = errorOf([&] {
    readMotorLog(write("nan.csv", std::string(kHeader) + "0,0.1,0,0.5,0.1,0\n0.001,0.1,nan,0.5,0.1,0\n"));
  });
  EXPECT_HAS(e, "nan.csv");
  EXPECT_HAS(e, "'dtheta_knee'");
  EXPECT_HAS(e, "row 2");
  e = errorOf([&] {
    readMotorLog(
        write("order.csv", std::string(kHeader) + "0,0,0,0,0,0\n0.002,0,0,0,0,0\n0.001,0,0,0,0,0\n"));
  });
  EXPECT_HAS(e, "'time'");
  EXPECT_HAS(e, "does not increase");
  e = errorOf([&] {
    readMotorLog(write("missing.csv", "time[s],theta_knee[rad],tau_knee[N m]\n0,0,0\n0.001,0,0\n"));
  });
  EXPECT_HAS(e, "'dtheta_knee'");
  EXPECT_HAS(e, "missing");
  e = errorOf([&] {
    readMotorLog(write(
        "pair.csv",
        "time[s],theta_knee[rad],dtheta_knee[rad/s],tau_knee[N m],q_knee[rad]\n0,0,0,0,0\n0.001,0,0,0,0\n"));
  });
  EXPECT_HAS(e, "'dq_knee'");
  e = errorOf([&] {
    readMotorLog(write("unit.csv",
                       "time[s],theta_knee[deg],dtheta_knee[rad/s],tau_knee[N m]\n0,0,0,0\n0.001,0,0,0\n"));
  });
  EXPECT_HAS(e, "'theta_knee'");
  EXPECT_HAS(e, "unit");
  e = errorOf([&] {
    readMotorLog(
        write("unknown.csv",
              std::string("time[s],theta_knee[rad],dtheta_knee[rad/s],tau_knee[N m],temp[furlong]\n") +
                  "0,0,0,0,1\n0.001,0,0,0,1\n"));
  });
  EXPECT_HAS(e, "'temp'");
  EXPECT_HAS(e, "unknown unit 'furlong'");
  e = errorOf([&] {
    readMotorLog(write("filt.csv",
                       std::string("# onboard_filter: 1.5\n") + kHeader + "0,0,0,0,0,0\n0.001,0,0,0,0,0\n"));
  });
  EXPECT_HAS(e, "onboard_filter");
  e = errorOf([&] {
    readMotorLog(
        write("uneven.csv",
              std::string(kHeader) + "0,0,0,0,0,0\n0.001,0,0,0,0,0\n0.0025,0,0,0,0,0\n0.0035,0,0,0,0,0\n"));
  });
  EXPECT_HAS(e, "mean period");
  e = errorOf([&] { readMotorLog(write("nojoint.csv", "time[s],v[V]\n0,1\n0.001,1\n")); });
  EXPECT_HAS(e, "no joint columns");
}

TEST(IdentLog, RecorderRoundTripAndIdentification) {
  // One second of the hanging experiment on one knee, noise-free, through CSV and back.
  const RecordOptions o = bruce::test::noiseFreeHangingWith(
      "knee_pitch_r", 1.5, 0.2, 9,
      [](bruce::model::JointParams& j) { j.stiffness = 180.0, j.motor_damping = 0.03; });
  const Recording r = record(o);
  EXPECT_FALSE(r.truth.floating_base);
  const std::string p = write("rec.csv", r.csv);
  const MotorLog log = readMotorLog(p);
  ASSERT_EQ(log.joints.size(), 1u);
  EXPECT_EQ(log.meta.at("seed"), "9");
  EXPECT_NEAR(log.time(log.time.size() - 1), 1.5, 1e-9);
  const IdentifyResult res = identify({log}, bruce::model::loadPlantParams(bruce::test::plantYaml()), {});
  const JointResult& jr = res.joints[0];
  std::printf("recorder, noise-free: K %.4f (180) D %.6f (0.03) J %.7f (0.00182) Fc %.3g delta %.3g\n",
              jr.params[0].value, jr.params[1].value, jr.params[2].value, jr.params[3].value,
              jr.params[4].value);
  ASSERT_TRUE(jr.fitted);
  EXPECT_NEAR(jr.params[0].value, 180.0, 0.005 * 180.0);
  EXPECT_NEAR(jr.params[2].value, 0.00182, 0.005 * 0.00182);
  EXPECT_NEAR(jr.params[1].value, 0.03, 0.02 * 0.03);
}
