// Bad input at every door of the `bruce` CLI (issue 12): each case runs the real binary and checks
// the promise - exit 2, one message naming the file and key or the option, nothing written in --out.
// The bad files are made here from the bundled data by plain text edits (not by the readers under
// test), so a reader that silently accepted them would fail the case.
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "bruce/identification/log_table.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using bruce::test::Result;
using bruce::test::run;

namespace {

std::string readText(const std::string& path) { return bruce::readFile(path); }

void writeText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// `text` with the first occurrence of `from` replaced (the case fails if it is absent).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test data lacks: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The promise for one bad command: exit 2, every fragment in the message, no --out folder.
void expectRefused(const std::string& args, const std::string& out,
                   const std::vector<std::string>& fragments) {
  const Result r = run(args + " --out " + out);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
  for (const auto& f : fragments)
    EXPECT_NE(r.out.find(f), std::string::npos) << args << ": no '" << f << "' in\n" << r.out;
  EXPECT_FALSE(fs::exists(out)) << args << " left " << out;
}

// The URDF's first link with an inertial, as written in data/bruce/bruce.urdf.
const char* const kBaseMass = R"(<mass value="1.31688922"/>)";

}  // namespace

// --- URDF physics (item 3) -----------------------------------------------------------------------

TEST(BadInput, UrdfMassesAreCheckedWithTheLinkNamed) {
  const std::string dir = bruce::test::tempDir("bad_urdf_mass");
  const std::string urdf = readText(bruce::test::urdf());
  for (const char* mass : {"-1", "0", "nan", "1e300", "inf"}) {
    const std::string f = dir + "/mass.urdf";
    writeText(f, replaced(urdf, kBaseMass, std::string(R"(<mass value=")") + mass + R"("/>)"));
    expectRefused("inspect --urdf " + f, dir + "/out", {f, "link base_link", "mass"});
  }
}

TEST(BadInput, UrdfInertiaMustBePositiveDefiniteAndPhysical) {
  const std::string dir = bruce::test::tempDir("bad_urdf_inertia");
  const std::string urdf = readText(bruce::test::urdf());
  // The base link's inertia line, replaced whole: find it from the file itself.
  const auto at = urdf.find("<inertia", urdf.find(kBaseMass));
  ASSERT_NE(at, std::string::npos);
  const std::string line = urdf.substr(at, urdf.find("/>", at) + 2 - at);
  struct Case {
    const char* inertia;
    const char* fragment;
  };
  for (const Case& c :
       {Case{R"(<inertia ixx="-0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>)", "positive definite"},
        Case{R"(<inertia ixx="0.01" ixy="0.02" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>)",
             "positive definite"},
        Case{R"(<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.01"/>)",
             "triangle inequality"},
        Case{R"(<inertia ixx="nan" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>)", "inertia"}}) {
    const std::string f = dir + "/inertia.urdf";
    writeText(f, replaced(urdf, line, c.inertia));
    expectRefused("inspect --urdf " + f, dir + "/out", {f, "link base_link", c.fragment});
  }
}

TEST(BadInput, UrdfJointLimitsMustBeOrdered) {
  const std::string dir = bruce::test::tempDir("bad_urdf_limit");
  const std::string f = dir + "/limit.urdf";
  // The first joint with a limit in the file is the right hip yaw.
  writeText(f, replaced(readText(bruce::test::urdf()), R"(lower="-1.5708" upper="1.5708")",
                        R"(lower="1.0" upper="-1.0")"));
  expectRefused("inspect --urdf " + f, dir + "/out", {f, "joint hip_yaw_r", "lower limit"});
}

TEST(BadInput, BundledUrdfPassesTheChecks) {
  // The checks must not refuse the real robot (its total mass from the URDF's own comment).
  bruce::model::Plant plant(bruce::test::urdf(), bruce::model::loadPlantParams(bruce::test::plantYaml()));
  EXPECT_NEAR(plant.totalMass(), 4.4497, 1e-3);
}

// --- Readers (item 3 of the brief: duplicates, folders, BOM and CRLF) -------------------------------

TEST(BadInput, DuplicateYamlKeysAreRefused) {
  const std::string dir = bruce::test::tempDir("bad_dup_yaml");
  const std::string plant = dir + "/plant.yaml";
  writeText(plant, "gravity: 9.81\n" + readText(bruce::test::plantYaml()) + "\ngravity: 1.0\n");
  expectRefused("inspect --plant " + plant, dir + "/out", {plant, "gravity", "twice"});
  const std::string cfg = dir + "/config.yaml";
  writeText(cfg, "simulation:\n  duration: 3.0\n  duration: 2.0\n");
  expectRefused("simulate --config " + cfg, dir + "/out", {cfg, "simulation.duration", "twice"});
}

TEST(BadInput, DuplicateJsonKeysInACompensationAreRefused) {
  const std::string dir = bruce::test::tempDir("bad_dup_json");
  writeText(dir + "/compensation.json", R"({"format": "bruce-compensation", "samples": 1, "samples": 2})");
  expectRefused("evaluate --compensation " + dir, dir + "/out",
                {dir + "/compensation.json", "samples", "twice"});
}

TEST(BadInput, AFolderGivenAsAFileIsNamed) {
  const std::string dir = bruce::test::tempDir("bad_folder");
  const std::string folder = dir + "/a_folder";
  fs::create_directories(folder);
  expectRefused("simulate --config " + folder, dir + "/out", {folder, "is a folder"});
  expectRefused("inspect --plant " + folder, dir + "/out", {folder, "is a folder"});
  expectRefused("inspect --urdf " + folder, dir + "/out", {folder, "is a folder"});
  expectRefused("identify --log " + folder, dir + "/out", {folder, "is a folder"});
  fs::create_directories(dir + "/export/compensation.json");
  expectRefused("evaluate --compensation " + dir + "/export", dir + "/out",
                {dir + "/export/compensation.json", "is a folder"});
}

TEST(BadInput, BomAndCrlfLogsReadLikeTheOriginal) {
  // The first 200 lines of a bundled log, then the same with a BOM, CRLF endings and a trailing
  // blank line: the reader must return the same table.
  const std::string dir = bruce::test::tempDir("bad_bom_log");
  std::ifstream in(bruce::test::source("data/logs/hanging_multisine.csv"));
  std::string lf, crlf = "\xEF\xBB\xBF";
  std::string line;
  for (int i = 0; i < 200 && std::getline(in, line); ++i) {
    lf += line + "\n";
    crlf += line + "\r\n";
  }
  crlf += "\r\n";
  writeText(dir + "/lf.csv", lf);
  writeText(dir + "/crlf.csv", crlf);
  const auto a = bruce::identification::readLogCsv(dir + "/lf.csv");
  const auto b = bruce::identification::readLogCsv(dir + "/crlf.csv");
  EXPECT_EQ(a.names, b.names);
  EXPECT_EQ(a.units, b.units);
  ASSERT_EQ(a.data.rows(), b.data.rows());
  EXPECT_TRUE(a.data == b.data);
}

TEST(BadInput, BomAndCrlfYamlReadsLikeTheOriginal) {
  const std::string dir = bruce::test::tempDir("bad_bom_yaml");
  std::string text = readText(bruce::test::plantYaml()), crlf = "\xEF\xBB\xBF";
  for (char ch : text) crlf += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
  writeText(dir + "/plant.yaml", crlf + "\r\n");
  const auto a = bruce::model::loadPlantParams(bruce::test::plantYaml());
  const auto b = bruce::model::loadPlantParams(dir + "/plant.yaml");
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    EXPECT_EQ(a.joints[i].name, b.joints[i].name);
    EXPECT_EQ(a.joints[i].stiffness, b.joints[i].stiffness);
  }
  EXPECT_EQ(a.actuators, b.actuators);
}

TEST(BadInput, CompensationSetupTimesAreBounded) {
  // A valid export written by writeCompensation, then one field edited in the text.
  const std::string dir = bruce::test::tempDir("bad_comp_setup");
  bruce::ilc::CompensationExport c;
  c.dt = 0.001;
  c.u = Eigen::MatrixXd::Zero(4, 3);
  c.trial.window = 0.004;
  c.P = Eigen::MatrixXd::Zero(3, 2);
  c.D = Eigen::MatrixXd::Zero(3, 2);
  c.model_hash = "fnv1a64:0123456789abcdef";
  c.version = "test";
  c.training = nlohmann::json::object();
  c.trial.settle = 8.0;
  c.trial.tail = 1.0;
  c.rtol = 1e-4;
  bruce::ilc::writeCompensation(dir, c);
  ASSERT_NO_THROW(bruce::ilc::readCompensation(dir));
  const std::string json = readText(dir + "/compensation.json");
  writeText(dir + "/compensation.json", replaced(json, "\"settle_s\": 8.0", "\"settle_s\": 1e9"));
  try {
    bruce::ilc::readCompensation(dir);
    ADD_FAILURE() << "settle_s 1e9 accepted";
  } catch (const bruce::InputError& e) {
    EXPECT_EQ(e.field(), "setup.settle_s");
  }
  // Huge 'samples' must be refused by counting the rows, not by sizing a table from it.
  writeText(dir + "/compensation.json", replaced(json, "\"samples\": 4", "\"samples\": 99999999"));
  EXPECT_THROW(bruce::ilc::readCompensation(dir), bruce::InputError);
}

// --- Command-line values --------------------------------------------------------------------------

TEST(BadInput, SimulateDurationIsCheckedLikeTheConfig) {
  const std::string dir = bruce::test::tempDir("bad_duration");
  // inf/1e9/-1/0/nan: out of (0, 3600]; 0.5 ends inside the 1 s settling; 1.2 before the push ends
  // (settle 1 s + push start 0.5 s + 8 ms in data/configs/stand_push.yaml).
  for (const char* d : {"inf", "1e9", "-1", "0", "nan", "0.5", "1.2"})
    expectRefused(std::string("simulate --duration ") + d, dir + "/out", {"--duration"});
}

TEST(BadInput, CommandLineValuesAreRangeChecked) {
  const std::string dir = bruce::test::tempDir("bad_values");
  const std::string out = dir + "/out";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"push --interval 0", "--interval"},
      {"push --interval -1", "--interval"},
      {"push --force nan", "--force"},
      {"verify --force nan", "--force"},
      {"verify --jobs 0", "--jobs"},
      {"push --controller ilc", "--controller"},
      {"push --push-force 1,nan,0", "--push-force"},
      {"push --push-force 1,0,0 --impulse 0.2", "--push-force"},
      {"verify --impulse 0.2 --force 10", "--impulse"},
      {"verify --no-improvement", "--no-improvement"},
      {"verify --sweep --audit-rtol 1e-5", "--audit-rtol"},
      {"verify --sweep --direction 90", "--direction"},
      {"record --amplitude -1", "--amplitude"},
      {"record --seed -1", "--seed"},
      {"identify --log data/logs/hanging_multisine.csv --segment -1", "--segment"},
      {"train --settle -1", "--settle"},
      {"train --markov-length 0", "--markov-length"},
      {"train --q-order 9", "--q-order"},
      {"train --q-cutoff 600", "--q-cutoff"},
      {"train --gamma 0", "--gamma"},
      {"train --window 0.4 --perturb-at 400", "--perturb-at"},
      {"inspect --base 0 0 inf 0 0 0", "--base"},
      {"inspect --q knee_pitch_r=nan", "--q knee_pitch_r"},
      {"evaluate --compensation " + dir + " --seed -1", "--seed"},
  };
  for (const auto& [args, option] : cases) expectRefused(args, out, {option});
}

TEST(BadInput, RecordNameStaysInsideOut) {
  const std::string dir = bruce::test::tempDir("bad_record_name");
  for (const char* name : {"../x", "sub/x", "..", "."})
    expectRefused(std::string("record --duration 0.1 --name ") + name, dir + "/out", {"--name"});
  EXPECT_FALSE(fs::exists(dir + "/x.csv"));
}

// --- The output folder (issue 13's rule, for every command) ---------------------------------------

TEST(BadInput, ANonEmptyOutFolderIsRefusedUnlessOverwrite) {
  const std::string dir = bruce::test::tempDir("bad_out_used");
  const std::string out = dir + "/out";
  fs::create_directories(out);
  writeText(out + "/stale.txt", "from an earlier run\n");
  Result r = run("simulate --duration 1.6 --out " + out);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not empty"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out + "/stale.txt"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  // --overwrite clears it first: the new run's files and nothing else.
  r = run("simulate --duration 1.6 --overwrite --out " + out);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(out + "/stale.txt"));
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

TEST(BadInput, OverwriteNeverClearsAFolderHoldingAnInput) {
  // evaluate --out onto the training folder: refused even with --overwrite (it holds --compensation).
  const std::string dir = bruce::test::tempDir("bad_out_input");
  writeText(dir + "/compensation.json", "{}");
  const Result r = run("evaluate --compensation " + dir + " --overwrite --out " + dir);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("holds the input"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/compensation.json"));
}
