// Logs as rigs write them (docs/logs.md, issue 15 item 4), from the independent rig generator
// (rig_log_generator.hpp): a 200 Hz link stream with dropouts beside the 1 kHz motor data, a
// clamped link, timestamp jitter, sample rates 500 Hz and 2 kHz, two experiments of the same
// joints combined. Seed 1 with the fit's (smooth) friction law: the bounds are issue 15's targets
// for hip pitch and knee (K within 1 %, D, J, F_c within 10 %); the hanging ankle's K is
// reported, not asserted (its spring barely deflects: docs/identification.md).
#include "rig_fit_check.hpp"

using namespace bruce::test;
using namespace bruce;
namespace id = bruce::identification;

namespace {

id::IdentifyOptions rigOptions() {
  id::IdentifyOptions io;
  io.segment = 0.05;  // the rig's torque noise is process noise (docs/identification.md)
  return io;
}

RigTally fitOne(const RigOptions& ro, const std::string& tag, unsigned long seed = 1) {
  const RigLog rl = generateRigLog(rigJoints(seed, RigFriction::Smooth), ro, seed);
  const id::MotorLog log = rigLogThroughCsv(rl, tag);
  const id::IdentifyResult r = id::identify({log}, model::loadPlantParams(plantYaml()), rigOptions());
  RigTally t;
  tallyRigFit(rl.joints, r, tag, t);
  return t;
}

void expectTargets(const RigTally& t) {
  EXPECT_EQ(t.converged, t.joints);
  EXPECT_LT(t.worst_k_hip_knee, 0.01);
  EXPECT_LT(t.worst_other_hip_knee, 0.10);
}

}  // namespace

TEST(IdentRigLogs, LinkStreamAt200HzWithDropouts) {
  RigOptions ro;
  ro.link_rate = 200;
  ro.link_dropout = 0.02;  // about one dropout of up to 40 ms every 0.25 s
  const RigLog rl = generateRigLog(rigJoints(1, RigFriction::Smooth), ro, 1);
  const id::MotorLog log = rigLogThroughCsv(rl, "link200");
  // The reader keeps the gaps as NaN in q and dq only.
  ASSERT_TRUE(log.joints.front().has_link);
  EXPECT_LT(log.joints.front().link_samples, static_cast<long>(log.time.size()) / 5 + 1);
  EXPECT_GT(log.joints.front().link_samples, static_cast<long>(log.time.size()) / 6);
  const id::IdentifyResult r = id::identify({log}, model::loadPlantParams(plantYaml()), rigOptions());
  RigTally t;
  tallyRigFit(rl.joints, r, "link200", t);
  // Hip pitch and knee to the targets. The hanging ankle is not asserted: its deflection (a few
  // 1e-5 rad) is below the Hermite interpolation error of a 200 Hz link stream at the chirp's
  // 40 Hz top ((w h)^4 / 384 = 0.7 % of the link motion), so it needs the link at the log rate.
  EXPECT_LT(t.worst_k_hip_knee, 0.01);
  EXPECT_LT(t.worst_other_hip_knee, 0.10);
  EXPECT_TRUE(r.joints[0].converged && r.joints[1].converged);
}

TEST(IdentRigLogs, ClampedLinkFixture) {
  // q constant: the motor works against the spring alone, so K and J are seen at every joint,
  // the ankle included (its spring deflects by the whole motor motion).
  RigOptions ro;
  ro.clamped = true;
  const RigLog rl = generateRigLog(rigJoints(1, RigFriction::Smooth), ro, 1);
  const id::IdentifyResult r =
      id::identify({rigLogThroughCsv(rl, "clamped")}, model::loadPlantParams(plantYaml()), rigOptions());
  RigTally t;
  tallyRigFit(rl.joints, r, "clamped", t);
  EXPECT_EQ(t.converged, t.joints);
  for (std::size_t k = 0; k < rl.joints.size(); ++k) {
    const RigJoint& tj = rl.joints[k];
    const auto& p = r.joints[k].params;
    EXPECT_NEAR(p[0].value / tj.K, 1.0, 0.01) << tj.name;
    EXPECT_NEAR(p[2].value / tj.J, 1.0, 0.01) << tj.name;
    // D is weakly excited against a clamp (the motor barely moves; knee D -12 %): D and F_c are
    // held to their reported 3-sigma intervals, not to 10 %.
    EXPECT_LE(std::abs(p[1].value - tj.D), 3 * p[1].sigma) << tj.name;
    EXPECT_LE(std::abs(p[3].value - tj.Fc), 3 * p[3].sigma) << tj.name;
    EXPECT_FALSE(r.joints[k].link_damping.identifiable);
  }
}

TEST(IdentRigLogs, TimestampJitter) {
  RigOptions ro;
  ro.jitter = 0.1;  // timestamps +-10 % of the period (steps +-20 %), the plant sampled then
  expectTargets(fitOne(ro, "jitter"));
}

TEST(IdentRigLogs, SampleRates500HzAnd2kHz) {
  for (const double rate : {500.0, 2000.0}) {
    RigOptions ro;
    ro.rate = rate;
    SCOPED_TRACE(rate);
    expectTargets(fitOne(ro, fmt::format("rate{}", static_cast<int>(rate))));
  }
}

TEST(IdentRigLogs, TwoExperimentsOfTheSameJointsCombined) {
  // Same joints (same truth), a second experiment with another seed and a weaker, narrower chirp;
  // both logs enter one fit (the parameters are shared).
  const std::vector<RigJoint> truth = rigJoints(1, RigFriction::Smooth);
  std::vector<RigJoint> second = truth;
  for (RigJoint& j : second) j.A *= 0.6, j.f1 = 25.0;
  RigOptions ro;
  ro.duration = 7.0;
  const id::MotorLog a = rigLogThroughCsv(generateRigLog(truth, ro, 41), "exp_a");
  const id::MotorLog b = rigLogThroughCsv(generateRigLog(second, ro, 42), "exp_b");
  const id::IdentifyResult r = id::identify({a, b}, model::loadPlantParams(plantYaml()), rigOptions());
  RigTally t;
  tallyRigFit(truth, r, "two experiments", t);
  expectTargets(t);
  for (const id::JointResult& j : r.joints) EXPECT_EQ(j.validation.size(), 2u) << j.joint;
}

TEST(IdentRigLogs, BadLinkStreamsAreInputErrorsNamingFileAndColumn) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  auto write = [&](const std::string& name, const std::string& body) {
    const std::string p = dir + "/bruce_rig_bad_" + name;
    std::FILE* f = std::fopen(p.c_str(), "w");
    std::fputs(body.c_str(), f);
    std::fclose(f);
    return p;
  };
  auto errorOf = [&](const std::string& name, const std::string& body) {
    try {
      (void)id::readMotorLog(write(name, body));
    } catch (const InputError& x) {
      return std::string(x.what());
    }
    return std::string();
  };
  const std::string head = "time[s],theta_k[rad],dtheta_k[rad/s],tau_k[N m],q_k[rad],dq_k[rad/s]\n";
  std::string rows;
  for (int k = 0; k < 20; ++k) rows += fmt::format("{},0,0,0,{}\n", 0.001 * k, k % 5 ? "," : "0,0");
  // q present, dq missing in the same row.
  std::string half = rows;
  half.replace(half.find(",0,0,0,0,0\n"), 11, ",0,0,0,0,\n");
  std::string e = errorOf("half.csv", head + half);
  EXPECT_NE(e.find("bruce_rig_bad_half.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("q_k"), std::string::npos) << e;
  // A missing motor cell stays an error (only link columns may have gaps).
  std::string motor = rows;
  motor.replace(motor.find(",0,0,0,0,0\n"), 11, ",,0,0,0,0\n");
  e = errorOf("motor.csv", head + motor);
  EXPECT_NE(e.find("theta_k"), std::string::npos) << e;
  EXPECT_NE(e.find("not a number"), std::string::npos) << e;
  // Jitter beyond 25 % of the period.
  std::string jit = head;
  for (int k = 0; k < 20; ++k) jit += fmt::format("{},0,0,0,0,0\n", 0.001 * k + (k == 7 ? 0.0004 : 0.0));
  e = errorOf("jitter.csv", jit);
  EXPECT_NE(e.find("time"), std::string::npos) << e;
  EXPECT_NE(e.find("jitter"), std::string::npos) << e;
  // A link column with no sample at all.
  std::string sparse = head;
  for (int k = 0; k < 40; ++k) sparse += fmt::format("{},0,0,0,,\n", 0.001 * k);
  e = errorOf("sparse.csv", sparse);
  EXPECT_NE(e.find("q_k"), std::string::npos) << e;
}
