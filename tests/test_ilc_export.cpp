// The export contract (ilc/compensation_file.hpp): export -> import is exact bit for bit, every
// bad or missing field is an InputError naming the file and the field; the model hash
// (ilc/plant_hash.hpp) and the elastic-joint merge of `bruce train --plant-elastic`.
#include "bruce/common/error.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/plant_hash.hpp"
#include "bruce/model/plant_params.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

using namespace bruce;
using bruce::ilc::CompensationExport;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool sameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!sameBits(a.data()[i], b.data()[i])) return false;
  return true;
}

CompensationExport sample() {
  CompensationExport c;
  c.u = Eigen::MatrixXd::Random(1500, 3) * 0.7;
  // Awkward doubles: not representable in decimal, subnormal, tiny, huge, negative zero.
  c.u(0, 0) = 0.1;
  c.u(1, 0) = 1.0 / 3.0;
  c.u(2, 1) = std::numeric_limits<double>::denorm_min();
  c.u(3, 2) = -0.0;
  c.u(4, 0) = 1e-300;
  c.u(5, 1) = -123456789.123456789;
  c.u(6, 2) = std::nextafter(1.0, 2.0);
  c.dt = 1e-3;
  c.window_start_relative_to_trigger = -0.002;
  c.trigger.threshold = 0.006;
  c.trigger.debounce = 2;
  c.trigger.holdoff = 500;
  c.trigger.rearm_quiet = 3;
  c.trigger_delay = 2;
  c.law = "pd";
  c.error_signal = "dcm";
  c.lead = 4;
  c.gamma = 0.05;
  c.d_fraction = 0.3;
  c.k_dcm = 1.5;
  c.P = Eigen::MatrixXd::Random(3, 2) * 100;
  c.D = Eigen::MatrixXd::Random(3, 2) * 10;
  c.q_order = 2;
  c.q_cutoff = 10.0 / 3.0;
  c.model_hash = "fnv1a64:0123456789abcdef";
  c.model_plant = "plant_trained.yaml";
  c.model_source = "data/bruce/plant.yaml";
  c.version = "0.1.0+test";
  c.seed = 18446744073709551615ULL;
  c.config = "data/configs/stand_push.yaml";
  c.rtol = 1e-6;
  c.training = {{"improvement", 0.30290000000000001}, {"x", {1.0 / 7.0, 2, "s"}}};
  return c;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void spit(const std::string& p, const std::string& s) { std::ofstream(p) << s; }

/// Write `c`, let `edit` change the JSON, and return the InputError of reading it back.
template <class Edit>
InputError readError(const std::string& tag, Edit edit) {
  const std::string dir = test::tempDir("export_" + tag);
  ilc::writeCompensation(dir, sample());
  nlohmann::json j = nlohmann::json::parse(slurp(dir + "/compensation.json"));
  edit(j, dir);
  spit(dir + "/compensation.json", j.dump(2));
  try {
    ilc::readCompensation(dir);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << tag << ": no InputError";
  return InputError("", "", "");
}

}  // namespace

TEST(CompensationExport, RoundTripIsExactBitForBit) {
  const std::string dir = test::tempDir("export_roundtrip");
  const CompensationExport a = sample();
  ilc::writeCompensation(dir, a);
  const CompensationExport b = ilc::readCompensation(dir);
  EXPECT_TRUE(sameBits(a.u, b.u));
  EXPECT_TRUE(std::signbit(b.u(3, 2)));
  EXPECT_TRUE(sameBits(a.P, b.P));
  EXPECT_TRUE(sameBits(a.D, b.D));
  for (auto [x, y] : {std::pair{a.dt, b.dt},
                      {a.window_start_relative_to_trigger, b.window_start_relative_to_trigger},
                      {a.window_start_relative_to_push, b.window_start_relative_to_push},
                      {a.trigger.threshold, b.trigger.threshold},
                      {a.gamma, b.gamma},
                      {a.d_fraction, b.d_fraction},
                      {a.k_dcm, b.k_dcm},
                      {a.q_cutoff, b.q_cutoff},
                      {a.trial.settle, b.trial.settle},
                      {a.trial.window, b.trial.window},
                      {a.rtol, b.rtol}})
    EXPECT_TRUE(sameBits(x, y)) << x << " vs " << y;
  EXPECT_EQ(a.trigger.debounce, b.trigger.debounce);
  EXPECT_EQ(a.trigger.holdoff, b.trigger.holdoff);
  EXPECT_EQ(a.trigger.rearm_quiet, b.trigger.rearm_quiet);
  EXPECT_EQ(a.trigger_delay, b.trigger_delay);
  EXPECT_EQ(b.startOffset(), -2);
  EXPECT_EQ(a.lead, b.lead);
  EXPECT_EQ(a.q_order, b.q_order);
  EXPECT_EQ(a.law, b.law);
  EXPECT_EQ(a.error_signal, b.error_signal);
  EXPECT_EQ(a.model_hash, b.model_hash);
  EXPECT_EQ(a.model_plant, b.model_plant);
  EXPECT_EQ(a.model_source, b.model_source);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.config, b.config);
  EXPECT_EQ(a.training, b.training);
  // Writing the import again gives the same bytes.
  const std::string dir2 = test::tempDir("export_roundtrip2");
  ilc::writeCompensation(dir2, b);
  EXPECT_EQ(slurp(dir + "/compensation.csv"), slurp(dir2 + "/compensation.csv"));
  EXPECT_EQ(slurp(dir + "/compensation.json"), slurp(dir2 + "/compensation.json"));
  // No temporary files left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2);
}

TEST(CompensationExport, MissingOrBadFieldsNameFileAndField) {
  struct Case {
    const char* tag;
    const char* field;
    std::function<void(nlohmann::json&)> edit;
  };
  const std::vector<Case> cases = {
      {"threshold", "trigger.threshold_m_per_s",
       [](nlohmann::json& j) { j["trigger"].erase("threshold_m_per_s"); }},
      {"threshold_type", "trigger.threshold_m_per_s",
       [](nlohmann::json& j) { j["trigger"]["threshold_m_per_s"] = "x"; }},
      {"debounce", "trigger.debounce_samples",
       [](nlohmann::json& j) { j["trigger"]["debounce_samples"] = 0; }},
      {"quantity", "trigger.quantity", [](nlohmann::json& j) { j["trigger"]["quantity"] = "com_speed"; }},
      {"dt", "sample_time_s", [](nlohmann::json& j) { j["sample_time_s"] = -1e-3; }},
      {"offset", "window_start_relative_to_trigger_s",
       [](nlohmann::json& j) { j["window_start_relative_to_trigger_s"] = -0.0025; }},
      {"units", "units.force", [](nlohmann::json& j) { j["units"]["force"] = "kN"; }},
      {"format", "format", [](nlohmann::json& j) { j["format"] = "other"; }},
      {"version_fmt", "format_version", [](nlohmann::json& j) { j["format_version"] = 3; }},  // 1, 2 are read
      {"hash", "model.hash", [](nlohmann::json& j) { j["model"]["hash"] = "md5:abc"; }},
      {"gains", "gains.P_l_N_per_m",
       [](nlohmann::json& j) {
         j["gains"]["P_l_N_per_m"] = {{1, 2}, {3, 4}};
       }},
      {"seed", "seed", [](nlohmann::json& j) { j["seed"] = -1; }},
      {"sw", "version", [](nlohmann::json& j) { j.erase("version"); }},
      {"window", "setup.window_s", [](nlohmann::json& j) { j["setup"]["window_s"] = 1.0; }},
      {"qorder", "q_filter.order", [](nlohmann::json& j) { j["q_filter"]["order"] = 12; }},
      {"integral", "setup.cic_integral_held_while_compensated",
       [](nlohmann::json& j) { j["setup"]["cic_integral_held_while_compensated"] = 1; }},
  };
  for (const Case& c : cases) {
    const InputError e = readError(c.tag, [&](nlohmann::json& j, const std::string&) { c.edit(j); });
    EXPECT_EQ(e.field(), c.field) << c.tag << ": " << e.what();
    EXPECT_NE(e.file().find("compensation.json"), std::string::npos) << c.tag;
  }
}

// The integral rule the export was trained with round-trips; an export written before the key
// existed was trained with CF-CIC's integral free and is replayed so.
TEST(CompensationExport, IntegralRuleRoundTripsAndDefaultsToFreeWhenAbsent) {
  for (const bool held : {true, false}) {
    const std::string dir = test::tempDir(held ? "export_integral_held" : "export_integral_free");
    CompensationExport a = sample();
    a.trial.hold_integral = held;
    ilc::writeCompensation(dir, a);
    EXPECT_EQ(ilc::readCompensation(dir).trial.hold_integral, held);
  }
  const std::string dir = test::tempDir("export_integral_absent");
  CompensationExport a = sample();
  a.trial.hold_integral = true;
  ilc::writeCompensation(dir, a);
  nlohmann::json j = nlohmann::json::parse(slurp(dir + "/compensation.json"));
  ASSERT_TRUE(j["setup"].contains("cic_integral_held_while_compensated"));
  j["setup"].erase("cic_integral_held_while_compensated");
  spit(dir + "/compensation.json", j.dump(2));
  EXPECT_FALSE(ilc::readCompensation(dir).trial.hold_integral);
}

TEST(CompensationExport, BadCsvNamesFileAndRow) {
  const std::string dir = test::tempDir("export_csv");
  ilc::writeCompensation(dir, sample());
  const std::string good = slurp(dir + "/compensation.csv");
  auto expectError = [&](const std::string& csv, const std::string& field_part) {
    spit(dir + "/compensation.csv", csv);
    try {
      ilc::readCompensation(dir);
      ADD_FAILURE() << "no error for " << field_part;
    } catch (const InputError& e) {
      EXPECT_NE(e.file().find("compensation.csv"), std::string::npos) << e.what();
      EXPECT_NE(e.field().find(field_part), std::string::npos) << e.what();
    }
  };
  // A cell that is not a number (row 3), a missing row, a wrong time column, a wrong header.
  std::string s = good;
  const std::size_t r3 = [&] {
    std::size_t p = 0;
    for (int i = 0; i < 3; ++i) p = s.find('\n', p) + 1;
    return p;
  }();
  s.replace(s.find(',', r3) + 1, 1, "x");
  expectError(s, "row 3, f_x[N]");
  expectError(good.substr(0, good.rfind('\n', good.size() - 2) + 1), "");
  std::string t = good;
  t.replace(t.find("\n0.001,") + 1, 5, "0.002");
  expectError(t, "row 2, t_from_window_start[s]");
  expectError("t,f_x,f_y,f_z\n" + good.substr(good.find('\n') + 1), "header");
  std::remove((dir + "/compensation.csv").c_str());
  try {
    ilc::readCompensation(dir);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("compensation.csv"), std::string::npos);
  }
}

TEST(PlantHash, Fnv1aTestVectorsAndStability) {
  EXPECT_EQ(ilc::fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(ilc::fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(ilc::fnv1a64("foobar"), 0x85944171f73967e8ULL);
  const model::PlantParams p = model::loadPlantParams(test::plantYaml());
  const std::string h = ilc::plantHash(p);
  EXPECT_EQ(h.size(), 24u);
  EXPECT_EQ(h.rfind("fnv1a64:", 0), 0u);
  // Saved and reloaded (what bruce train trains on): the same doubles, the same hash.
  const std::string dir = test::tempDir("plant_hash");
  model::savePlantParams(p, dir + "/p.yaml");
  EXPECT_EQ(ilc::plantHash(model::loadPlantParams(dir + "/p.yaml")), h);
  // The file name and the joint order do not matter; one ulp of one stiffness does.
  model::PlantParams q = p;
  q.source = "elsewhere.yaml";
  std::swap(q.joints[0], q.joints[3]);
  EXPECT_EQ(ilc::plantHash(q), h);
  q.joints[2].stiffness = std::nextafter(q.joints[2].stiffness, 1e9);
  EXPECT_NE(ilc::plantHash(q), h);
  model::PlantParams r = p;
  r.contact.friction += 0.1;
  EXPECT_NE(ilc::plantHash(r), h);
  model::PlantParams f = p;  // the motor-side Coulomb friction counts too
  f.joints[2].motor_coulomb = 0.01;
  EXPECT_NE(ilc::plantHash(f), h);
  // And the hardware-like laws: backlash, the Stribeck rise, payloads (docs/hardware_truth.md);
  // the hardware-like truth saved and reloaded keeps its hash.
  model::PlantParams b = p;
  b.joints[2].backlash = 0.003;
  EXPECT_NE(ilc::plantHash(b), h);
  model::PlantParams st = p;
  st.joints[2].motor_static_friction = 0.045;
  EXPECT_NE(ilc::plantHash(st), h);
  model::PlantParams pl = p;
  pl.payloads.push_back({"electronics", "base_link", 0.35, Eigen::Vector3d(-0.03, 0, 0.1)});
  EXPECT_NE(ilc::plantHash(pl), h);
  const model::PlantParams hw = model::loadPlantParams(test::source("data/bruce/plant_hardware.yaml"));
  model::savePlantParams(hw, dir + "/hw.yaml");
  EXPECT_EQ(ilc::plantHash(model::loadPlantParams(dir + "/hw.yaml")), ilc::plantHash(hw));
}

TEST(PlantHash, ElasticJointsComeFromTheIdentifiedFile) {
  const model::PlantParams standing = model::loadPlantParams(test::plantYaml());
  model::PlantParams hanging = standing;
  hanging.floating_base = false;
  hanging.contact.enabled = false;
  for (auto& j : hanging.joints)
    if (j.mode == model::JointMode::Elastic) {
      j.stiffness *= 1.1;
      j.motor_inertia *= 0.9;
      j.motor_damping += 0.01;
      j.link_damping += 0.001;
      j.torque_limit = 99;
    }
  const model::PlantParams m = ilc::withElasticJoints(standing, hanging, "id.yaml");
  EXPECT_TRUE(m.floating_base);
  EXPECT_TRUE(m.contact.enabled);
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    const auto& a = m.joints[i];
    const auto& s = standing.joints[i];
    if (s.mode != model::JointMode::Elastic) {
      EXPECT_EQ(ilc::plantHash(m).empty(), false);
      EXPECT_EQ(a.hold_kp, s.hold_kp);
      continue;
    }
    EXPECT_EQ(a.stiffness, s.stiffness * 1.1);
    EXPECT_EQ(a.motor_inertia, s.motor_inertia * 0.9);
    EXPECT_EQ(a.motor_damping, s.motor_damping + 0.01);
    EXPECT_EQ(a.link_damping, s.link_damping + 0.001);
    EXPECT_EQ(a.torque_limit, s.torque_limit) << "the torque limit stays the standing robot's";
  }
  // A missing and a non-elastic joint: one error naming the file, the field and both joints.
  model::PlantParams partial = hanging;
  partial.joints.erase(partial.joints.begin() + 1);
  for (auto& j : partial.joints)
    if (j.name == "knee_pitch_l") j.mode = model::JointMode::Rigid;
  try {
    ilc::withElasticJoints(standing, partial, "id.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "id.yaml");
    EXPECT_EQ(e.field(), "joints");
    EXPECT_NE(std::string(e.what()).find(standing.joints[1].name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("knee_pitch_l"), std::string::npos) << e.what();
  }
}
