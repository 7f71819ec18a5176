// bruce campaign plan: the campaign file's axes expanded into cases, seeded draws reproducible and
// in range, the published splitmix64 stream, and bad campaign files refused (exit 2, file and key
// named, nothing written).
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "bruce/model/plant_params.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace bruce::campaign;

namespace {

fs::path tempDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("bruce_campaign_plan_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string writeText(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

// Every option takes a value except "compare" (a flag); "nope" does not exist.
OptionKind anyOption(const std::string&, const std::string& o) {
  if (o == "nope") return OptionKind::Unknown;
  return o == "compare" ? OptionKind::Flag : OptionKind::Value;
}

std::string runBruce(const std::string& args, int& rc) {
  const std::string err =
      (fs::temp_directory_path() / ("campaign_plan_err_" + std::to_string(::getpid()))).string();
  const std::string cmd =
      "cd " BRUCE_SOURCE_DIR " && " BRUCE_BINARY_DIR "/bin/bruce " + args + " 2>" + err + " >/dev/null";
  rc = std::system(cmd.c_str());
  rc = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(CampaignPlan, SplitMix64IsThePublishedStream) {
  // Vigna's splitmix64.c from state 1234567 (the values Rosetta Code's "Pseudo-random
  // numbers/Splitmix64" task lists): the draws depend on this generator only.
  std::uint64_t s = 1234567;
  EXPECT_EQ(splitmix64(s), 6457827717110365317ull);
  EXPECT_EQ(splitmix64(s), 3203168211198807973ull);
  EXPECT_EQ(splitmix64(s), 9817491932198370423ull);
  EXPECT_EQ(splitmix64(s), 4593380528125082431ull);
  EXPECT_EQ(splitmix64(s), 16408922859458223821ull);
}

TEST(CampaignPlan, AxesExpandToTheirProductLastAxisFastest) {
  const fs::path d = tempDir("product");
  const std::string f = writeText(d / "c.yaml", R"(command: push
options: {settle: 2, compare: true, window: 1.5}
axes:
  controller: [pd, qp, cic]
  direction: {from: 0, to: 337.5, step: 22.5, unit: deg}
  impulse: {from: 0.1, to: 0.3, count: 3}
)");
  const Campaign c = loadCampaign(f, anyOption);
  ASSERT_EQ(c.axes.size(), 3u);
  ASSERT_EQ(c.axes[1].values.size(), 16u);  // 0, 22.5, ..., 337.5 inclusive
  EXPECT_EQ(c.axes[1].values.front(), "0");
  EXPECT_EQ(c.axes[1].values.back(), "337.5");
  EXPECT_EQ(c.axes[1].unit, "deg");
  EXPECT_EQ(c.axes[2].values, (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  const auto cases = expandCases(c);
  ASSERT_EQ(cases.size(), 3u * 16u * 3u);
  std::set<std::vector<std::string>> distinct;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& k = cases[i];
    EXPECT_EQ(k.index, i);
    // Mixed-radix digits of the index, the last axis fastest.
    EXPECT_EQ(k.values[2], c.axes[2].values[i % 3]);
    EXPECT_EQ(k.values[1], c.axes[1].values[(i / 3) % 16]);
    EXPECT_EQ(k.values[0], c.axes[0].values[i / 48]);
    distinct.insert(k.values);
  }
  EXPECT_EQ(distinct.size(), cases.size());
  // The command line: the command, the fixed options (the flag without a value), then the axes.
  EXPECT_EQ(cases[5].args,
            (std::vector<std::string>{"push", "--settle", "2", "--compare", "--window", "1.5", "--controller",
                                      "pd", "--direction", "22.5", "--impulse", "0.3"}));
  EXPECT_EQ(cases[5].folder, "cases/c0005");
  std::set<std::uint64_t> seeds;
  for (const auto& k : cases) seeds.insert(k.seed);
  EXPECT_EQ(seeds.size(), cases.size());  // distinct per case (64-bit mix; a collision would be a bug)
  fs::remove_all(d);
}

TEST(CampaignPlan, SeededDrawsAreReproducibleInRangeAndDependOnTheSeed) {
  const fs::path d = tempDir("draws");
  auto campaign = [&](int seed) {
    return loadCampaign(writeText(d / ("c" + std::to_string(seed) + ".yaml"),
                                  "command: push\nseed: " + std::to_string(seed) +
                                      "\naxes:\n  impulse: {uniform: [0.05, 0.9], count: 200}\n"
                                      "  seed: {integers: [3, 9], count: 50}\ncase_seed: pushes\n"),
                        anyOption);
  };
  const Campaign a = campaign(7), b = campaign(7), c = campaign(8);
  EXPECT_EQ(a.axes[0].values, b.axes[0].values);
  EXPECT_EQ(a.axes[1].values, b.axes[1].values);
  EXPECT_NE(a.axes[0].values, c.axes[0].values);
  double sum = 0;
  for (const auto& v : a.axes[0].values) {
    const double x = std::stod(v);
    EXPECT_GE(x, 0.05);
    EXPECT_LT(x, 0.9);
    sum += x;
  }
  // Mean of 200 uniform draws on [0.05, 0.9): 0.475, standard error 0.85/sqrt(12*200) = 0.017;
  // 5 standard errors.
  EXPECT_NEAR(sum / 200, 0.475, 5 * 0.0174);
  std::set<std::string> ints(a.axes[1].values.begin(), a.axes[1].values.end());
  for (const auto& v : ints) EXPECT_TRUE(v >= "3" && v <= "9" && v.size() == 1) << v;
  EXPECT_EQ(ints.size(), 7u);  // 50 draws from 7 values: each is missed with probability (6/7)^50 < 1e-3
  // The first draw by hand from the published generator: state = seed ^ FNV-1a("impulse"), one
  // splitmix64 step seeds the stream, the top 53 bits of the next output scale to [0, 1).
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : std::string("impulse")) h = (h ^ ch) * 1099511628211ull;
  std::uint64_t s0 = 7 ^ h;
  std::uint64_t stream = splitmix64(s0);
  const double u = static_cast<double>(splitmix64(stream) >> 11) * 0x1.0p-53;
  EXPECT_EQ(std::stod(a.axes[0].values[0]), 0.05 + 0.85 * u);  // printed shortest-round-trip: exact
  // Each case gets its seed on the named option.
  const auto cases = expandCases(a);
  EXPECT_EQ(cases[3].args.back(), std::to_string(cases[3].seed));
  EXPECT_EQ(cases[3].args[cases[3].args.size() - 2], "--pushes");
  fs::remove_all(d);
}

TEST(CampaignPlan, BadCampaignFilesNameTheFileAndKey) {
  const fs::path d = tempDir("bad");
  struct Bad {
    std::string text, key;
  };
  const std::vector<Bad> bad = {
      {"command: push\naxes: {impulse: [1]}\nextra: 1\n", "extra"},
      {"command: fly\naxes: {impulse: [1]}\n", "command"},
      {"axes: {impulse: [1]}\n", "command"},
      {"command: push\n", "axes"},
      {"command: push\naxes: {nope: [1]}\n", "axes.nope"},
      {"command: push\naxes: {out: [a]}\n", "axes.out"},
      {"command: push\noptions: {compare: maybe}\naxes: {impulse: [1]}\n", "options.compare"},
      {"command: push\naxes: {impulse: []}\n", "axes.impulse"},
      {"command: push\naxes: {impulse: {from: 0, to: 1}}\n", "axes.impulse"},
      {"command: push\naxes: {impulse: {from: 0, to: 1, step: -1}}\n", "axes.impulse.step"},
      {"command: push\naxes: {impulse: {from: 0, to: 1, stride: 1}}\n", "axes.impulse.stride"},
      {"command: push\naxes: {impulse: {uniform: [1, 0], count: 3}}\n", "axes.impulse.uniform"},
      {"command: push\naxes: {impulse: {uniform: [0, 1]}}\n", "axes.impulse.count"},
      {"command: push\naxes: {impulse: [1]}\noptions: {impulse: 2}\n", "axes.impulse"},
      {"command: push\naxes: {impulse: [1]}\nmap: {x: impulse, y: direction}\n", "map.y"},
      {"command: push\naxes: {impulse: [1]}\nseed: -3\n", "seed"},
      {"command: push\naxes: {impulse: [1, 2}\n", ""},
  };
  for (const auto& b : bad) {
    const std::string f = writeText(d / "bad.yaml", b.text);
    try {
      loadCampaign(f, anyOption);
      ADD_FAILURE() << "accepted:\n" << b.text;
    } catch (const bruce::InputError& e) {
      EXPECT_EQ(e.file(), f) << b.text;
      EXPECT_EQ(e.field(), b.key) << b.text << " -> " << e.what();
    }
  }
  fs::remove_all(d);
}

TEST(CampaignPlan, TheCliRefusesBadFilesAndValuesWithExit2WritingNothing) {
  const fs::path d = tempDir("cli");
  const fs::path out = d / "out";
  // A name the command does not have; a value the command's own check refuses (push --impulse is
  // at least 0); an unknown key.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"command: push\naxes: {impulsee: [0.1]}\n", "axes.impulsee"},
      {"command: push\naxes: {impulse: [0.1, -1]}\n", "--impulse"},
      {"command: push\naxes: {impulse: [0.1]}\nsettle: 3\n", "settle"},
  };
  for (const auto& [text, what] : bad) {
    const std::string f = writeText(d / "bad.yaml", text);
    int rc = 0;
    const std::string err = runBruce("campaign plan " + f + " --out " + out.string(), rc);
    EXPECT_EQ(rc, 2) << err;
    EXPECT_NE(err.find(f), std::string::npos) << err;
    EXPECT_NE(err.find(what), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out)) << text;
  }
  // A good one writes the plan; planning into it again is refused without --overwrite.
  const std::string f =
      writeText(d / "good.yaml", "command: push\naxes: {impulse: [0.1, 0.2], direction: [0, 90]}\n");
  int rc = 0;
  std::string err = runBruce("campaign plan " + f + " --out " + out.string(), rc);
  EXPECT_EQ(rc, 0) << err;
  const Plan p = readPlan(out.string());
  EXPECT_EQ(p.cases.size(), 4u);
  std::ifstream csv(out / "cases.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "case,seed,folder,impulse,direction");
  err = runBruce("campaign plan " + f + " --out " + out.string(), rc);
  EXPECT_EQ(rc, 2) << err;
  err = runBruce("campaign plan " + f + " --out " + out.string() + " --overwrite", rc);
  EXPECT_EQ(rc, 0) << err;
  // run without a case outside Slurm, and a case out of range: exit 2.
  err = runBruce("campaign run " + out.string(), rc);
  EXPECT_EQ(rc, 2) << err;
  err = runBruce("campaign run " + out.string() + " --case 4", rc);
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("--case"), std::string::npos) << err;
  fs::remove_all(d);
}

TEST(CampaignPlan, ModelErrorAxesScaleTheBasePlantAsThePlantLoaderReadsIt) {
  const fs::path d = tempDir("plant");
  const std::string base = bruce::test::plantYaml();
  const std::string f = writeText(d / "c.yaml", "command: push\noptions: {plant: " + base +
                                                    "}\naxes:\n  plant.joints.*.stiffness: [0.5, 1.25]\n"
                                                    "  plant.elastic_defaults.motor_damping: [3]\n");
  const Campaign c = loadCampaign(f, anyOption);
  EXPECT_EQ(c.base_plant, base);
  const Plan p = writePlan(c, (d / "out").string(), false,
                           [](const std::vector<std::string>&) { return std::string(); });
  ASSERT_EQ(p.cases.size(), 2u);
  // The case's --plant is its scaled copy (the base is not passed); the runner fills in the folder.
  EXPECT_EQ(p.cases[1].args, (std::vector<std::string>{"push", "--plant", "{campaign}/plants/c0001.yaml"}));
  // Read back by the project's own plant loader (strict: an unknown or malformed key would throw).
  const bruce::model::PlantParams ref = bruce::model::loadPlantParams(base);
  for (std::size_t k = 0; k < 2; ++k) {
    const double factor = k == 0 ? 0.5 : 1.25;
    const bruce::model::PlantParams q = bruce::model::loadPlantParams(
        (d / "out" / "plants" / ("c000" + std::to_string(k) + ".yaml")).string());
    ASSERT_EQ(q.joints.size(), ref.joints.size());
    int elastic = 0;
    for (std::size_t j = 0; j < ref.joints.size(); ++j) {
      if (ref.joints[j].mode != bruce::model::JointMode::Elastic) continue;
      ++elastic;
      EXPECT_EQ(q.joints[j].stiffness, factor * ref.joints[j].stiffness) << ref.joints[j].name;
      EXPECT_EQ(q.joints[j].motor_damping, 3 * ref.joints[j].motor_damping) << ref.joints[j].name;
      EXPECT_EQ(q.joints[j].motor_inertia, ref.joints[j].motor_inertia) << ref.joints[j].name;
    }
    EXPECT_EQ(elastic, 10);
    EXPECT_EQ(q.contact.stiffness, ref.contact.stiffness);  // another "stiffness", not on the path
  }
  // A path that matches nothing, a factor that is not positive, no base plant: refused.
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"options: {plant: " + base + "}\naxes: {plant.joints.*.stiffnes: [2]}\n",
            "axes.plant.joints.*.stiffnes"},
           {"options: {plant: " + base + "}\naxes: {plant.joints.*.stiffness: [0]}\n",
            "axes.plant.joints.*.stiffness[0]"},
           {"axes: {plant.joints.*.stiffness: [2]}\n", "options.plant"}}) {
    try {
      loadCampaign(writeText(d / "bad.yaml", "command: push\n" + text), anyOption);
      ADD_FAILURE() << text;
    } catch (const bruce::InputError& e) {
      EXPECT_EQ(e.field(), key) << e.what();
    }
  }
  fs::remove_all(d);
}

TEST(CampaignPlan, EveryCommandsLineIsCheckedByItsOwnParserWithoutCrashing) {
  // The check parses each case with the command's own CLI, whose options write into the
  // command's argument struct: evaluate (defaults captured from it) aborted with a double free
  // when that struct did not outlive the parse.
  const fs::path d = tempDir("parsers");
  const std::vector<std::string> files = {
      "command: evaluate\noptions: {compensation: out/train}\naxes: {plant: [a.yaml, b.yaml], seed: [1, "
      "2]}\n",
      "command: verify\naxes: {k-scale: [0.5, 1], force: [10, 20]}\n",
      "command: train\naxes: {iterations: [2, 3]}\n",
      "command: identify\naxes: {log: [a.csv, b.csv]}\n",
      "command: record\naxes: {seed: {integers: [0, 9], count: 3}}\n",
      "command: simulate\naxes: {duration: [0.5, 1]}\n"};
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string f = writeText(d / ("c" + std::to_string(i) + ".yaml"), files[i]);
    int rc = 0;
    const std::string err =
        runBruce("campaign plan " + f + " --out " + (d / ("out" + std::to_string(i))).string(), rc);
    EXPECT_EQ(rc, 0) << files[i] << err;
  }
  fs::remove_all(d);
}

TEST(CampaignPlan, TheCommandsFlagsArePassedWithoutAValue) {
  // `skip-model: true` (evaluate) and `compare: true` (push) are CLI11 flags bound to a bool: the
  // case's command line must carry `--skip-model` alone. The option lookup read CLI11's type size,
  // which is 1 for such flags, and wrote `--skip-model true`, which the parser refuses: every
  // bundled campaign with a flag failed to plan.
  const fs::path d = tempDir("flags");
  const std::vector<std::pair<std::string, std::string>> files = {
      {"command: evaluate\noptions: {compensation: out/train, skip-model: true}\naxes: {seed: [1, 2]}\n",
       "--skip-model"},
      {"command: push\noptions: {compare: true}\naxes: {impulse: [0.1, 0.2]}\n", "--compare"}};
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string f = writeText(d / ("f" + std::to_string(i) + ".yaml"), files[i].first);
    const fs::path out = d / ("out" + std::to_string(i));
    int rc = 0;
    const std::string err = runBruce("campaign plan " + f + " --out " + out.string(), rc);
    ASSERT_EQ(rc, 0) << files[i].first << err;
    std::ifstream in(out / "cases.jsonl");
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      const nlohmann::json c = nlohmann::json::parse(line);
      const std::vector<std::string> args = c.at("args").get<std::vector<std::string>>();
      const auto it = std::find(args.begin(), args.end(), files[i].second);
      ASSERT_NE(it, args.end()) << line;
      EXPECT_TRUE(it + 1 == args.end() || (*(it + 1) != "true" && (it + 1)->rfind("--", 0) == 0)) << line;
      ++n;
    }
    EXPECT_EQ(n, 2);
  }
  fs::remove_all(d);
}
