// Bad input gets one clear error naming the file and the field.
#include "bruce/common/error.hpp"
#include "bruce/identification/log_table.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

using namespace bruce::model;
using namespace bruce::scenario;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string write(const std::string& name, const std::string& text) {
  static const std::string dir = bruce::test::tempDir("inputs");
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// The bundled plant.yaml with one regex replacement.
std::string plantWith(const std::string& name, const std::string& from, const std::string& to,
                      bool all = false) {
  const std::string text = std::regex_replace(
      slurp(bruce::test::plantYaml()), std::regex(from), to,
      all ? std::regex_constants::format_default : std::regex_constants::format_first_only);
  EXPECT_NE(text, slurp(bruce::test::plantYaml())) << "pattern not found: " << from;
  return write(name, text);
}

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const bruce::InputError& e) {
    return e.what();
  }
  return "<no error>";
}

#define EXPECT_HAS(hay, needle) EXPECT_NE((hay).find(needle), std::string::npos) << (hay)

}  // namespace

TEST(Inputs, NegativeStiffnessNamesFileAndField) {
  const std::string f = plantWith("neg.yaml", "knee_pitch_r:  \\{mode: elastic, stiffness: 250.0\\}",
                                  "knee_pitch_r:  {mode: elastic, stiffness: -5.0}");
  const std::string e = errorOf([&] { loadPlantParams(f); });
  EXPECT_HAS(e, f);
  EXPECT_HAS(e, "joints.knee_pitch_r.stiffness");
  EXPECT_HAS(e, "positive");
}

TEST(Inputs, UnknownKeyAndWrongTypeAreErrors) {
  std::string e = errorOf([&] { loadPlantParams(plantWith("unk.yaml", "exponent: 1.5", "exponnent: 1.5")); });
  EXPECT_HAS(e, "contact.exponnent");
  EXPECT_HAS(e, "unknown key");
  e = errorOf([&] { loadPlantParams(plantWith("type.yaml", "friction: 0.8", "friction: lots")); });
  EXPECT_HAS(e, "contact.friction");
  EXPECT_HAS(e, "number");
  e = errorOf([&] { loadPlantParams(plantWith("nan.yaml", "friction: 0.8", "friction: .nan")); });
  EXPECT_HAS(e, "finite");
  e = errorOf(
      [&] { loadPlantParams(plantWith("mode.yaml", "mode: held, position: 0.0}", "mode: floppy}")); });
  EXPECT_HAS(e, "mode");
  EXPECT_HAS(e, "floppy");
}

TEST(Inputs, MalformedYaml) {
  const std::string f = write("bad.yaml", "joints: {hip: [1, 2\ncontact: ]\n");
  const std::string e = errorOf([&] { loadPlantParams(f); });
  EXPECT_HAS(e, f);
  EXPECT_HAS(e, "not valid YAML");
  EXPECT_HAS(e, "line");
}

TEST(Inputs, MissingFile) {
  const std::string e = errorOf([&] { loadPlantParams("/nonexistent/plant.yaml"); });
  EXPECT_HAS(e, "/nonexistent/plant.yaml");
  EXPECT_HAS(e, "cannot open");
}

TEST(Inputs, MalformedUrdf) {
  const std::string f =
      write("bad.urdf", "<robot name=\"x\"><link name=\"a\"><inertial><mass value=\"1\"/></link></robot>");
  const std::string e = errorOf([&] { Plant p(f, loadPlantParams(bruce::test::plantYaml())); });
  EXPECT_HAS(e, f);
  EXPECT_HAS(e, "URDF");
}

TEST(Inputs, ContactOnAMissingLink) {
  const std::string f = plantWith("link.yaml", "r_toe:  \\{frame: r_toe,", "r_toe:  {frame: r_toes,");
  const std::string e = errorOf([&] { Plant p(bruce::test::urdf(), loadPlantParams(f)); });
  EXPECT_HAS(e, f);
  EXPECT_HAS(e, "contact.points.r_toe.frame");
  EXPECT_HAS(e, "r_toes");
}

TEST(Inputs, JointTheUrdfLacks) {
  const std::string f = plantWith("joint.yaml", "hip_yaw_r", "hip_yow_r", true);
  const std::string e = errorOf([&] { Plant p(bruce::test::urdf(), loadPlantParams(f)); });
  EXPECT_HAS(e, f);
  EXPECT_HAS(e, "joints.hip_yow_r");
  EXPECT_HAS(e, "URDF");
}

TEST(Inputs, RunConfigErrors) {
  const std::string base = slurp(bruce::test::standConfig());
  std::string e = errorOf([&] {
    loadSimConfig(write("c1.yaml", std::regex_replace(base, std::regex("type: cvode"), "type: euler")));
  });
  EXPECT_HAS(e, "integrator.type");
  EXPECT_HAS(e, "euler");
  e = errorOf([&] {
    loadSimConfig(write("c2.yaml", std::regex_replace(base, std::regex("duration: 0.008"), "duration: -1")));
  });
  EXPECT_HAS(e, "push.duration");
}

TEST(Inputs, PlantParamsRoundTrip) {
  const PlantParams a = loadPlantParams(bruce::test::plantYaml());
  const std::string f = write("round.yaml", "");
  savePlantParams(a, f);
  const PlantParams b = loadPlantParams(f);
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    EXPECT_EQ(a.joints[i].name, b.joints[i].name);
    EXPECT_EQ(a.joints[i].mode, b.joints[i].mode);
    EXPECT_EQ(a.joints[i].stiffness, b.joints[i].stiffness);
    EXPECT_EQ(a.joints[i].motor_inertia, b.joints[i].motor_inertia);
    EXPECT_EQ(a.joints[i].hold_position, b.joints[i].hold_position);
  }
  EXPECT_EQ(a.actuators, b.actuators);
  EXPECT_EQ(a.contact.stiffness, b.contact.stiffness);
}

// --- Logs ---------------------------------------------------------------------------------
TEST(Inputs, LogReaderRefusesBadLogs) {
  using bruce::identification::readLogCsv;
  const std::string good = "time[s],q_knee[rad]\n0.000,0.1\n0.001,0.2\n0.002,0.3\n";
  EXPECT_EQ(readLogCsv(write("good.csv", good)).data.rows(), 3);
  std::string e = errorOf([&] { readLogCsv(write("nan.csv", "time[s],q[rad]\n0,1\n0.001,nan\n")); });
  EXPECT_HAS(e, "nan.csv");
  EXPECT_HAS(e, "'q'");
  EXPECT_HAS(e, "row 2");
  e = errorOf([&] { readLogCsv(write("order.csv", "time[s],q[rad]\n0,1\n0.002,1\n0.001,1\n")); });
  EXPECT_HAS(e, "does not increase");
  e = errorOf([&] { readLogCsv(write("notime.csv", "t[s],q[rad]\n0,1\n0.001,1\n")); });
  EXPECT_HAS(e, "'time'");
  EXPECT_HAS(e, "missing");
  e = errorOf([&] { readLogCsv(write("unit.csv", "time[ms],q[rad]\n0,1\n1,1\n")); });
  EXPECT_HAS(e, "unit");
  e = errorOf(
      [&] { readLogCsv(write("gap.csv", "time[s],q[rad]\n0,1\n0.001,1\n0.002,1\n0.1,1\n0.101,1\n")); });
  EXPECT_HAS(e, "gap");
  e = errorOf([&] { readLogCsv(write("hdr.csv", "time,q\n0,1\n0.001,1\n")); });
  EXPECT_HAS(e, "name[unit]");
}
