// The campaign file and the case table (docs/campaigns.md, "The campaign file").
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "csv_field.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace bruce::campaign {

namespace {

const std::vector<std::string>& knownCommands() {
  static const std::vector<std::string> k{"push",     "verify",   "train", "evaluate",
                                          "identify", "simulate", "record"};
  return k;
}

// Options the runner owns: the output folder, and what main() adds to every command.
bool reservedOption(const std::string& o) { return o == "out" || o == "o" || o == "overwrite"; }

constexpr std::size_t kMaxCases = 10'000'000;

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file, key, what);
  }
  std::string scalar(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a single value");
    return n.Scalar();
  }
  double number(const YAML::Node& n, const std::string& key) const {
    const std::string s = scalar(n, key);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      fail(key, "must be a number, got '" + s + "'");
    }
    if (used != s.size()) fail(key, "must be a number, got '" + s + "'");
    if (!std::isfinite(v)) fail(key, "must be finite, got '" + s + "'");
    return v;
  }
  long long integer(const YAML::Node& n, const std::string& key, long long lo, long long hi) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(key, fmt::format("must be a whole number in [{}, {}], got {}", lo, hi, scalar(n, key)));
    return static_cast<long long>(v);
  }
  void onlyKeys(const YAML::Node& m, const std::string& path, const std::set<std::string>& allowed) const {
    for (const auto& kv : m) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) {
        std::string names;
        for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
        fail(path.empty() ? k : path + "." + k, "unknown key (known: " + names + ")");
      }
    }
  }
};

// A range's value i, rounded to 12 significant digits so 0.1 + 2 * 0.1 reads 0.3.
std::string rangeValue(double from, double step, std::size_t i) {
  const double v = from + static_cast<double>(i) * step;
  return fmt::format("{:.12g}", v == 0 ? 0.0 : v);
}

std::uint64_t axisStream(std::uint64_t seed, const std::string& name) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  std::uint64_t s = seed ^ h;
  return splitmix64(s);
}

Axis readAxis(const Reader& r, const std::string& name, const YAML::Node& n, std::uint64_t seed) {
  Axis a;
  a.name = name;
  const std::string key = "axes." + name;
  if (n.IsSequence()) {
    a.kind = "list";
    if (n.size() == 0) r.fail(key, "must list at least one value");
    for (std::size_t i = 0; i < n.size(); ++i)
      a.values.push_back(r.scalar(n[i], fmt::format("{}[{}]", key, i)));
    return a;
  }
  if (!n.IsMap())
    r.fail(key, "must be a list of values or a map (from/to/step, from/to/count, uniform, integers)");
  r.onlyKeys(n, key, {"from", "to", "step", "count", "uniform", "integers", "unit"});
  if (n["unit"]) a.unit = r.scalar(n["unit"], key + ".unit");
  if (n["from"] || n["to"]) {
    a.kind = "range";
    if (!n["from"] || !n["to"]) r.fail(key, "a range needs both from and to");
    if (n["uniform"] || n["integers"]) r.fail(key, "a range cannot also be a random draw");
    if (!!n["step"] == !!n["count"]) r.fail(key, "a range needs exactly one of step and count");
    const double from = r.number(n["from"], key + ".from"), to = r.number(n["to"], key + ".to");
    if (n["step"]) {
      const double step = r.number(n["step"], key + ".step");
      if (!(step > 0)) r.fail(key + ".step", "must be positive");
      if (to < from) r.fail(key + ".to", "must not be below from");
      const double count = std::floor((to - from) / step * (1 + 1e-12) + 1e-9) + 1;
      if (count > static_cast<double>(kMaxCases)) r.fail(key + ".step", "gives too many values");
      for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i)
        a.values.push_back(rangeValue(from, step, i));
    } else {
      const long long count = r.integer(n["count"], key + ".count", 1, static_cast<long long>(kMaxCases));
      const double step = count > 1 ? (to - from) / static_cast<double>(count - 1) : 0.0;
      for (long long i = 0; i < count; ++i)
        a.values.push_back(rangeValue(from, step, static_cast<std::size_t>(i)));
    }
    return a;
  }
  if (!!n["uniform"] == !!n["integers"])
    r.fail(key, "must be a list, a range (from/to) or one random draw (uniform or integers)");
  if (n["step"]) r.fail(key + ".step", "only a range has a step");
  if (!n["count"]) r.fail(key + ".count", "a random draw needs a count");
  const long long count = r.integer(n["count"], key + ".count", 1, static_cast<long long>(kMaxCases));
  const bool ints = !!n["integers"];
  const std::string dkey = key + (ints ? ".integers" : ".uniform");
  const YAML::Node b = ints ? n["integers"] : n["uniform"];
  if (!b.IsSequence() || b.size() != 2) r.fail(dkey, "must be [low, high]");
  std::uint64_t state = axisStream(seed, name);
  if (ints) {
    a.kind = "integers";
    const long long lo = r.integer(b[0], dkey + "[0]", 0, 1LL << 62),
                    hi = r.integer(b[1], dkey + "[1]", 0, 1LL << 62);
    if (hi < lo) r.fail(dkey, "high must not be below low");
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    for (long long i = 0; i < count; ++i)
      a.values.push_back(std::to_string(lo + static_cast<long long>(splitmix64(state) % span)));
  } else {
    a.kind = "uniform";
    const double lo = r.number(b[0], dkey + "[0]"), hi = r.number(b[1], dkey + "[1]");
    if (!(hi > lo)) r.fail(dkey, "high must be above low");
    for (long long i = 0; i < count; ++i) {
      const double u = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;  // [0, 1)
      a.values.push_back(fmt::format("{}", lo + (hi - lo) * u));                  // round-trips exactly
    }
  }
  return a;
}

}  // namespace

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::string fnv1a64Hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", h);
}

bool isPlantAxis(const std::string& axis) { return axis.rfind("plant.", 0) == 0 && axis.size() > 6; }

namespace {

// Multiplies every number at `segs` (from index i) under `n`; returns how many it scaled.
int scaleAt(YAML::Node n, const std::vector<std::string>& segs, std::size_t i, double f,
            const std::string& file, const std::string& path) {
  if (i == segs.size()) {
    if (!n.IsScalar()) return 0;
    double v = 0;
    std::size_t used = 0;
    try {
      v = std::stod(n.Scalar(), &used);
    } catch (const std::exception&) {
      throw InputError(file, path, "is not a number ('" + n.Scalar() + "')");
    }
    if (used != n.Scalar().size()) throw InputError(file, path, "is not a number ('" + n.Scalar() + "')");
    n = fmt::format("{}", v * f);
    return 1;
  }
  int count = 0;
  if (segs[i] == "*") {
    if (n.IsMap())
      for (auto kv : n) count += scaleAt(kv.second, segs, i + 1, f, file, path);
    else if (n.IsSequence())
      for (std::size_t k = 0; k < n.size(); ++k) count += scaleAt(n[k], segs, i + 1, f, file, path);
  } else if (n.IsMap() && n[segs[i]]) {
    count += scaleAt(n[segs[i]], segs, i + 1, f, file, path);
  }
  return count;
}

}  // namespace

std::string scaledPlant(const std::string& base, const std::vector<std::pair<std::string, double>>& factors) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(base);
  } catch (const YAML::Exception& e) {
    throw InputError(base, "", std::string("cannot read the plant file: ") + e.what());
  }
  for (const auto& [path, f] : factors) {
    std::vector<std::string> segs;
    std::stringstream ss(path);
    for (std::string seg; std::getline(ss, seg, '.');) segs.push_back(seg);
    if (scaleAt(root, segs, 0, f, base, path) == 0)
      throw InputError(base, path, "matches no number in the plant file");
  }
  YAML::Emitter out;
  out << root;
  return out.c_str();
}

Campaign loadCampaign(const std::string& path, const OptionLookup& lookup) {
  Reader r{path};
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("", "cannot read the campaign file");
  std::stringstream ss;
  ss << in.rdbuf();
  Campaign c;
  c.file = path;
  c.fingerprint = fnv1a64Hex(ss.str());
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());
  } catch (const YAML::Exception& e) {
    r.fail("", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) r.fail("", "must be a map (command, options, axes, ...)");
  r.onlyKeys(root, "", {"name", "command", "seed", "options", "axes", "case_seed", "units", "map"});
  if (!root["command"])
    r.fail("command", "is required (one of push, verify, train, evaluate, identify, simulate, record)");
  c.command = r.scalar(root["command"], "command");
  if (std::find(knownCommands().begin(), knownCommands().end(), c.command) == knownCommands().end())
    r.fail("command",
           "unknown command '" + c.command + "' (push, verify, train, evaluate, identify, simulate, record)");
  c.name = root["name"] ? r.scalar(root["name"], "name") : fs::path(path).stem().string();
  if (root["seed"]) c.seed = static_cast<std::uint64_t>(r.integer(root["seed"], "seed", 0, 1LL << 62));
  std::set<std::string> seen;
  auto checkOption = [&](const std::string& key, const std::string& name) {
    if (reservedOption(name)) r.fail(key, "is set by the campaign runner (each case writes its own folder)");
    if (seen.count(name)) r.fail(key, "is given twice (as a fixed option and an axis, or twice)");
    seen.insert(name);
    const OptionKind k = lookup(c.command, name);
    if (k == OptionKind::Unknown) r.fail(key, "'" + c.command + "' has no option --" + name);
    return k;
  };
  if (const YAML::Node o = root["options"]) {
    if (!o.IsMap()) r.fail("options", "must be a map of option: value");
    for (const auto& kv : o) {
      const std::string name = kv.first.as<std::string>(), key = "options." + name;
      const OptionKind k = checkOption(key, name);
      const std::string v = r.scalar(kv.second, key);
      if (k == OptionKind::Flag) {
        if (v != "true" && v != "false") r.fail(key, "is a flag: true or false, got '" + v + "'");
        if (v == "true") c.options.emplace_back(name, "");
      } else {
        c.options.emplace_back(name, v);
      }
    }
  }
  if (!root["axes"]) r.fail("axes", "is required (at least one axis)");
  const YAML::Node axes = root["axes"];
  if (!axes.IsMap() || axes.size() == 0)
    r.fail("axes", "must be a map of option: values, with at least one axis");
  std::size_t total = 1;
  for (const auto& kv : axes) {
    const std::string name = kv.first.as<std::string>();
    if (isPlantAxis(name)) {
      if (seen.count(name)) r.fail("axes." + name, "is given twice");
      seen.insert(name);
      c.axes.push_back(readAxis(r, name, kv.second, c.seed));
      for (std::size_t i = 0; i < c.axes.back().values.size(); ++i) {
        const double f = r.number(YAML::Node(c.axes.back().values[i]), fmt::format("axes.{}[{}]", name, i));
        if (!(f > 0)) r.fail(fmt::format("axes.{}[{}]", name, i), "a model-error factor must be positive");
      }
      if (total > kMaxCases / c.axes.back().values.size())
        r.fail("axes." + name, fmt::format("more than {} cases", kMaxCases));
      total *= c.axes.back().values.size();
      continue;
    }
    if (checkOption("axes." + name, name) == OptionKind::Flag)
      r.fail("axes." + name, "is a flag; an axis needs an option that takes a value");
    c.axes.push_back(readAxis(r, name, kv.second, c.seed));
    if (total > kMaxCases / c.axes.back().values.size())
      r.fail("axes." + name, fmt::format("more than {} cases", kMaxCases));
    total *= c.axes.back().values.size();
  }
  bool plant_axes = false;
  for (const auto& a : c.axes) plant_axes = plant_axes || isPlantAxis(a.name);
  if (plant_axes) {
    if (lookup(c.command, "plant") != OptionKind::Value)
      r.fail("axes", "'" + c.command + "' has no --plant option for the model-error axes (plant.*)");
    for (const auto& [n, v] : c.options)
      if (n == "plant") c.base_plant = v;
    if (c.base_plant.empty())
      r.fail("options.plant", "the model-error axes (plant.*) scale this plant.yaml: give it");
    std::vector<std::pair<std::string, double>> unit;
    for (const auto& a : c.axes)
      if (isPlantAxis(a.name)) unit.emplace_back(a.name.substr(6), 1.0);
    try {
      scaledPlant(c.base_plant, unit);
    } catch (const InputError& e) {
      r.fail(e.field().empty() ? "options.plant" : "axes.plant." + e.field(), e.what());
    }
  }
  if (root["case_seed"]) {
    c.case_seed_option = r.scalar(root["case_seed"], "case_seed");
    if (checkOption("case_seed", c.case_seed_option) != OptionKind::Value)
      r.fail("case_seed", "must name an option that takes a value (e.g. seed)");
  }
  if (const YAML::Node u = root["units"]) {
    if (!u.IsMap()) r.fail("units", "must be a map of option: unit");
    for (const auto& kv : u) {
      const std::string name = kv.first.as<std::string>();
      if (!seen.count(name)) r.fail("units." + name, "is neither a fixed option nor an axis");
      c.units[name] = r.scalar(kv.second, "units." + name);
    }
    for (auto& a : c.axes)
      if (c.units.count(a.name)) {
        if (!a.unit.empty()) r.fail("units." + a.name, "the axis gives its unit already");
        a.unit = c.units[a.name];
      }
  }
  if (const YAML::Node m = root["map"]) {
    if (!m.IsMap()) r.fail("map", "must be a map (x, y, series, title)");
    r.onlyKeys(m, "map", {"x", "y", "series", "title"});
    auto axisName = [&](const char* k, bool required) {
      const std::string key = std::string("map.") + k;
      if (!m[k]) {
        if (required) r.fail(key, "is required");
        return std::string();
      }
      const std::string v = r.scalar(m[k], key);
      for (const auto& a : c.axes)
        if (a.name == v) return v;
      // y may name a column of the table instead: a value map (MapSpec::valueMap).
      if (std::string(k) == "y" && v.rfind("summary.", 0) == 0 && v.size() > 8) return v;
      r.fail(key,
             "'" + v + "' is not an axis" + (std::string(k) == "y" ? " (nor a summary.<key> column)" : ""));
    };
    c.map.x = axisName("x", true);
    c.map.y = axisName("y", true);
    c.map.series = axisName("series", false);
    if (c.map.x == c.map.y) r.fail("map.y", "must differ from map.x");
    c.map.title = m["title"] ? r.scalar(m["title"], "map.title") : c.name;
  }
  return c;
}

std::vector<Case> expandCases(const Campaign& c) {
  std::size_t total = 1;
  for (const auto& a : c.axes) total *= a.values.size();
  const int width = std::max<int>(4, static_cast<int>(std::to_string(total - 1).size()));
  std::vector<Case> cases(total);
  for (std::size_t i = 0; i < total; ++i) {
    Case& k = cases[i];
    k.index = i;
    std::uint64_t s = c.seed + 0x632BE59BD9B4E019ull * (i + 1);
    k.seed = splitmix64(s) >> 33;  // 31 bits: every command's --seed takes it
    k.folder = fmt::format("cases/c{:0{}}", i, width);
    k.values.resize(c.axes.size());
    std::size_t rest = i;
    for (std::size_t a = c.axes.size(); a-- > 0;) {  // the last axis varies fastest
      k.values[a] = c.axes[a].values[rest % c.axes[a].values.size()];
      rest /= c.axes[a].values.size();
    }
    k.args = {c.command};
    for (const auto& [name, value] : c.options) {
      if (name == "plant" && !c.base_plant.empty()) continue;  // replaced by the case's scaled copy
      k.args.push_back("--" + name);
      if (!value.empty()) k.args.push_back(value);
    }
    for (std::size_t a = 0; a < c.axes.size(); ++a) {
      if (isPlantAxis(c.axes[a].name)) continue;
      k.args.push_back("--" + c.axes[a].name);
      k.args.push_back(k.values[a]);
    }
    if (!c.base_plant.empty()) {
      k.args.push_back("--plant");
      k.args.push_back(std::string(kCampaignDirToken) + "/plants/" + fs::path(k.folder).filename().string() +
                       ".yaml");
    }
    if (!c.case_seed_option.empty()) {
      k.args.push_back("--" + c.case_seed_option);
      k.args.push_back(std::to_string(k.seed));
    }
  }
  return cases;
}

std::string casesCsv(const Plan& p) {
  std::ostringstream o;
  o << "case,seed,folder";
  for (const auto& a : p.campaign.axes)
    o << ',' << csvField(a.unit.empty() ? a.name : a.name + "[" + a.unit + "]");
  o << '\n';
  for (const auto& k : p.cases) {
    o << k.index << ',' << k.seed << ',' << csvField(k.folder);
    for (const auto& v : k.values) o << ',' << csvField(v);
    o << '\n';
  }
  return o.str();
}

namespace {

nlohmann::ordered_json planJson(const Plan& p) {
  const Campaign& c = p.campaign;
  nlohmann::ordered_json j;
  j["format"] = "bruce-campaign-plan-1";
  j["name"] = c.name;
  j["command"] = c.command;
  j["campaign_file"] = c.file;
  j["campaign_fingerprint"] = c.fingerprint;
  j["seed"] = c.seed;
  j["case_seed_option"] = c.case_seed_option;
  j["base_plant"] = c.base_plant;
  j["options"] = nlohmann::ordered_json::array();
  for (const auto& [n, v] : c.options) j["options"].push_back({n, v});
  j["units"] = c.units;
  j["axes"] = nlohmann::ordered_json::array();
  for (const auto& a : c.axes)
    j["axes"].push_back({{"name", a.name}, {"kind", a.kind}, {"unit", a.unit}, {"values", a.values}});
  j["map"] = {{"x", c.map.x}, {"y", c.map.y}, {"series", c.map.series}, {"title", c.map.title}};
  // Only a plan that changes the default says so: the plans of campaign files stay as they were.
  if (c.outcome_exit_codes != std::vector<int>{0, 1}) j["outcome_exit_codes"] = c.outcome_exit_codes;
  j["cases"] = nlohmann::ordered_json::array();
  for (const auto& k : p.cases)
    j["cases"].push_back(
        {{"case", k.index}, {"seed", k.seed}, {"folder", k.folder}, {"values", k.values}, {"args", k.args}});
  return j;
}

}  // namespace

Plan writePlan(const Campaign& c, const std::string& dir, bool overwrite, const ArgumentCheck& check) {
  return writePlan(Plan{c, expandCases(c)}, dir, overwrite, check);
}

Plan writePlan(const Plan& plan, const std::string& dir, bool overwrite, const ArgumentCheck& check) {
  const Plan& p = plan;
  const Campaign& c = p.campaign;
  for (const auto& k : p.cases) {
    if (k.values.size() != c.axes.size())
      throw std::logic_error(fmt::format("writePlan: case {} has {} values for {} axes", k.index,
                                         k.values.size(), c.axes.size()));
    std::vector<std::string> args = k.args;
    args.insert(args.end(), {"--out", (fs::path(dir) / k.folder).string()});
    const std::string err = check(args);
    if (!err.empty()) {
      std::string where;
      for (std::size_t a = 0; a < c.axes.size(); ++a)
        where += fmt::format("{}{}={}", where.empty() ? "" : ", ", c.axes[a].name, k.values[a]);
      throw InputError(c.file, "", fmt::format("case {} ({}): {}", k.index, where, err));
    }
  }
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir, ec)) {
    if (!overwrite)
      throw InputError("", "--out",
                       "'" + dir + "' is not empty (use --overwrite to replace a previous plan)");
    if (!fs::exists(fs::path(dir) / "plan.json"))
      throw InputError("", "--out",
                       "'" + dir + "' is not a campaign folder (no plan.json): refusing to clear it");
    fs::remove_all(dir, ec);
  }
  fs::create_directories(fs::path(dir) / "cases", ec);
  if (ec) throw InputError("", "--out", "cannot create '" + dir + "': " + ec.message());
  if (!c.base_plant.empty()) {
    fs::create_directories(fs::path(dir) / "plants", ec);
    for (const auto& k : p.cases) {
      std::vector<std::pair<std::string, double>> factors;
      for (std::size_t a = 0; a < c.axes.size(); ++a)
        if (isPlantAxis(c.axes[a].name))
          factors.emplace_back(c.axes[a].name.substr(6), std::stod(k.values[a]));
      writeFileAtomic(
          (fs::path(dir) / "plants" / (fs::path(k.folder).filename().string() + ".yaml")).string(),
          "# " + c.base_plant + " with model-error factors (bruce campaign plan, case " +
              std::to_string(k.index) + ")\n" + scaledPlant(c.base_plant, factors) + "\n");
    }
  }
  if (!c.file.empty()) {
    std::ifstream in(c.file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    writeFileAtomic((fs::path(dir) / "campaign.yaml").string(), text.str());
  }
  updatePlan(p, dir);
  return p;
}

void updatePlan(const Plan& p, const std::string& dir) {
  writeFileAtomic((fs::path(dir) / "cases.csv").string(), casesCsv(p));
  // One case a line (line i = case i): what an array task reads instead of the whole plan.
  std::string lines;
  for (const auto& k : p.cases)
    lines += nlohmann::ordered_json({{"case", k.index},
                                     {"seed", k.seed},
                                     {"folder", k.folder},
                                     {"values", k.values},
                                     {"args", k.args}})
                 .dump() +
             "\n";
  writeFileAtomic((fs::path(dir) / "cases.jsonl").string(), lines);
  writeFileAtomic((fs::path(dir) / "plan.json").string(),
                  planJson(p).dump(1) + "\n");  // last: marks the plan done
}

namespace {

void readHeader(const nlohmann::json& j, const std::string& file, Campaign& c) {
  if (j.at("format") != "bruce-campaign-plan-1") throw InputError(file, "format", "not a campaign plan");
  c.name = j.at("name");
  c.command = j.at("command");
  c.file = j.at("campaign_file");
  c.fingerprint = j.at("campaign_fingerprint");
  c.seed = j.at("seed");
  c.case_seed_option = j.at("case_seed_option");
  c.base_plant = j.value("base_plant", std::string());
  for (const auto& o : j.at("options")) c.options.emplace_back(o.at(0), o.at(1));
  c.units = j.at("units").get<std::map<std::string, std::string>>();
  for (const auto& a : j.at("axes"))
    c.axes.push_back({a.at("name"), a.at("kind"), a.at("unit"), a.at("values")});
  c.map = {j.at("map").at("x"), j.at("map").at("y"), j.at("map").at("series"), j.at("map").at("title")};
  if (j.contains("outcome_exit_codes"))
    c.outcome_exit_codes = j.at("outcome_exit_codes").get<std::vector<int>>();
}

Case readCase(const nlohmann::json& k) {
  return {k.at("case"), k.at("seed"), k.at("folder"), k.at("values"), k.at("args")};
}

}  // namespace

Plan readPlan(const std::string& dir) {
  const std::string file = (fs::path(dir) / "plan.json").string();
  std::ifstream in(file);
  if (!in)
    throw InputError(file, "", "cannot read the plan (run `bruce campaign plan FILE --out DIR` first)");
  Plan p;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    readHeader(j, file, p.campaign);
    for (const auto& k : j.at("cases")) p.cases.push_back(readCase(k));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "", std::string("malformed plan: ") + e.what());
  }
  for (std::size_t i = 0; i < p.cases.size(); ++i)
    if (p.cases[i].index != i) throw InputError(file, "cases", "cases out of order");
  return p;
}

Plan readPlanForCase(const std::string& dir, std::size_t index) {
  const std::string file = (fs::path(dir) / "plan.json").string();
  const std::string lines_file = (fs::path(dir) / "cases.jsonl").string();
  if (!fs::exists(lines_file)) return readPlan(dir);  // a plan written before cases.jsonl
  std::string text;
  try {
    text = readFile(file);
  } catch (const std::exception&) {
    throw InputError(file, "", "cannot read the plan (run `bruce campaign plan FILE --out DIR` first)");
  }
  // plan.json is written with one-space indentation and "cases" last: the header is what precedes
  // the top-level key (JSON strings hold no raw newline, so the token is the key's).
  const std::string key = "\n \"cases\": [";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return readPlan(dir);
  Plan p;
  try {
    std::string head = text.substr(0, at);
    while (!head.empty() && (head.back() == ',' || std::isspace(static_cast<unsigned char>(head.back()))))
      head.pop_back();
    readHeader(nlohmann::json::parse(head + "\n}"), file, p.campaign);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "", std::string("malformed plan: ") + e.what());
  }
  const std::string lines = readFile(lines_file);
  std::size_t n = 0, begin = std::string::npos, end = 0;
  for (std::size_t pos = 0; pos < lines.size(); ++n) {
    const std::size_t nl = lines.find('\n', pos);
    const std::size_t stop = nl == std::string::npos ? lines.size() : nl;
    if (n == index) begin = pos, end = stop;
    pos = stop + 1;
  }
  p.cases.resize(n);  // the others stay empty: only `index` is run
  if (begin == std::string::npos) return p;
  try {
    p.cases[index] = readCase(nlohmann::json::parse(lines.substr(begin, end - begin)));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(lines_file, "", std::string("malformed case line: ") + e.what());
  }
  if (p.cases[index].index != index) throw InputError(lines_file, "case", "cases out of order");
  return p;
}

}  // namespace bruce::campaign
