// The Stribeck law's breakaway written to the identified plant (identify.cpp applyResult): where the
// kept fit is the Stribeck law, plant.yaml gets motor_static_friction = F_c + the fitted breakaway
// excess and motor_stribeck_velocity = v_st, the plant's law (docs/hardware_truth.md) being the fit's.
// The log comes from the independent rig generator (Stribeck friction on a sharp sign), not the recorder.
#include "rig_fit_check.hpp"

#include "bruce/model/plant_params.hpp"

using namespace bruce::test;
using namespace bruce;
namespace id = bruce::identification;

TEST(IdentStribeckWritten, StaticFrictionAndStribeckVelocityGoToThePlant) {
  std::vector<RigJoint> js = rigJoints(5, RigFriction::Stribeck);
  js.resize(2);  // hip pitch and knee: the springs the hanging log determines
  const RigLog rl = generateRigLog(js, RigOptions{}, 5);
  const model::PlantParams nominal = model::loadPlantParams(plantYaml());
  id::IdentifyOptions io;
  io.segment = 0.05;
  io.friction = id::FrictionLaw::Stribeck;
  const id::IdentifyResult r = id::identify({rigLogThroughCsv(rl, "stribeck_written")}, nominal, io);
  const model::PlantParams out = id::applyResult(nominal, r);
  ASSERT_EQ(r.joints.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const id::JointResult& j = r.joints[k];
    const RigJoint& t = js[k];
    ASSERT_TRUE(j.fitted && j.converged) << j.message;
    ASSERT_EQ(j.friction_law, "stribeck");
    ASSERT_TRUE(j.params[3].identifiable) << j.message;
    const model::JointParams* p = out.find(t.name);
    ASSERT_TRUE(p);
    std::printf("%s: F_c %.4g (truth %.4g), F_s %.4g (truth %.4g), v_st %.4g (truth %.4g)\n", t.name.c_str(),
                p->motor_coulomb, t.Fc, p->motor_static_friction, t.Fs, p->motor_stribeck_velocity, t.v_st);
    EXPECT_DOUBLE_EQ(p->motor_coulomb, j.params[3].value);
    EXPECT_DOUBLE_EQ(p->motor_static_friction, j.params[3].value + j.stribeck_excess);
    EXPECT_DOUBLE_EQ(p->motor_stribeck_velocity, j.stribeck_velocity);
    EXPECT_DOUBLE_EQ(p->motor_coulomb_velocity, 0.02) << "the fit's sharp sign";
    EXPECT_GT(p->motor_static_friction, p->motor_coulomb) << "a breakaway above the Coulomb level";
    // Against the generator's law (breakaway 1.6 F_c decaying over 0.1 rad/s on a sign 2x sharper
    // than the fit's): F_s and v_st trade along a ridge (measured here F_s +24-27 %, v_st -34-36 %), so
    // the torque is compared, by the plant's own friction function, at 2.5-25 times the fit's sign
    // width; 15 % (measured 2-10 %). The plant with F_c alone (before) is 33 % low at 0.05 rad/s.
    model::JointParams coulomb_only = *p;
    coulomb_only.motor_static_friction = 0;
    for (const double w : {0.05, 0.1, 0.2, 0.5}) {
      const double truth = rigFriction(t, w), with = model::motorDryFriction(*p, w);
      EXPECT_NEAR(with / truth, 1.0, 0.15) << "at " << w << " rad/s";
      if (w <= 0.1) {
        EXPECT_LT(std::abs(with - truth), std::abs(model::motorDryFriction(coulomb_only, w) - truth))
            << "the breakaway pair brings the plant's friction closer at " << w << " rad/s";
      }
    }
  }
  // A kept law other than Stribeck leaves the nominal (absent) static friction.
  io.friction = id::FrictionLaw::Sharp;
  const model::PlantParams sharp =
      id::applyResult(nominal, id::identify({rigLogThroughCsv(rl, "stribeck_sharp")}, nominal, io));
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(sharp.find(js[k].name)->motor_static_friction, nominal.find(js[k].name)->motor_static_friction);
}
