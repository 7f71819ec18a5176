#include "bruce/ilc/compensation_file.hpp"

#include "bruce/common/atomic_file.hpp"
#include "bruce/common/error.hpp"
#include "bruce/common/input_file.hpp"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace bruce::ilc {

namespace {

const char* const kCsvHeader = "t_from_window_start[s],f_x[N],f_y[N],f_z[N]";
const char* const kTriggerDefinition =
    "sqrt(c_dot_x^2 + c_dot_y^2): the horizontal (x, y) norm of the CoM error rate e_E_dot = -c_dot (CIC), "
    "c_dot the world-frame CoM velocity of the observation at the control tick; fires when it is strictly "
    "greater than the threshold for debounce consecutive samples, after the player was armed by "
    "rearm_quiet consecutive samples at or below it; after the window, holdoff samples of zero output "
    "before it can arm again";

const char* const kAdaptationDefinition =
    "d = v(T + estimate_samples) - v(T - baseline_samples), v = (c_dot_x, c_dot_y) as the player sees it, "
    "T the trigger tick; r = reference_rate_change_m_per_s (the training push's d); rotate: G = [r.d, "
    "-(r x d); r x d, r.d] / |r|^2 = s R(theta), played if scale_range[0] <= s <= scale_range[1] and "
    "|theta| <= max_angle_rad; project: a = r.d / |r|^2, G = a I, played if a is in scale_range; played "
    "f_xy = G u_xy, f_z = s u_z (a u_z), from tick T + estimate_samples on; otherwise zero";

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Typed access with the dotted field name in every error.
class Fields {
 public:
  Fields(const nlohmann::json& root, std::string file) : root_(root), file_(std::move(file)) {}
  const nlohmann::json& at(const std::string& dotted) const {
    const nlohmann::json* j = &root_;
    std::size_t pos = 0;
    while (pos <= dotted.size()) {
      const std::size_t dot = dotted.find('.', pos);
      const std::string key = dotted.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
      if (!j->is_object() || !j->contains(key)) throw InputError(file_, dotted, "missing");
      j = &(*j)[key];
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
    return *j;
  }
  double number(const std::string& f) const {
    const nlohmann::json& j = at(f);
    if (!j.is_number()) throw InputError(file_, f, "must be a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) throw InputError(file_, f, "must be finite");
    return v;
  }
  double positive(const std::string& f) const {
    const double v = number(f);
    if (!(v > 0)) throw InputError(file_, f, "must be positive");
    return v;
  }
  long long integer(const std::string& f, long long lo, long long hi) const {
    const nlohmann::json& j = at(f);
    if (!j.is_number_integer()) throw InputError(file_, f, "must be an integer");
    const long long v = j.get<long long>();
    if (v < lo || v > hi)
      throw InputError(file_, f, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  /// A JSON array of exactly two finite numbers.
  Eigen::Vector2d pair(const std::string& f) const {
    const nlohmann::json& j = at(f);
    if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number() ||
        !std::isfinite(j[0].get<double>()) || !std::isfinite(j[1].get<double>()))
      throw InputError(file_, f, "must be an array of two finite numbers");
    return {j[0].get<double>(), j[1].get<double>()};
  }
  std::string string(const std::string& f) const {
    const nlohmann::json& j = at(f);
    if (!j.is_string()) throw InputError(file_, f, "must be a string");
    return j.get<std::string>();
  }
  Eigen::MatrixXd matrix(const std::string& f, int rows, int cols) const {
    const nlohmann::json& j = at(f);
    const std::string what =
        "must be a " + std::to_string(rows) + " x " + std::to_string(cols) + " array of numbers";
    if (!j.is_array() || j.size() != static_cast<std::size_t>(rows)) throw InputError(file_, f, what);
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      const nlohmann::json& row = j[static_cast<std::size_t>(r)];
      if (!row.is_array() || row.size() != static_cast<std::size_t>(cols)) throw InputError(file_, f, what);
      for (int c = 0; c < cols; ++c) {
        const nlohmann::json& v = row[static_cast<std::size_t>(c)];
        if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(file_, f, what);
        m(r, c) = v.get<double>();
      }
    }
    return m;
  }

 private:
  const nlohmann::json& root_;
  std::string file_;
};

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  // ERANGE with a finite result is a subnormal (exact as printed by %.17g); overflow gives inf.
  return (errno == 0 || errno == ERANGE) && end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

int CompensationExport::startOffset() const {
  return static_cast<int>(std::lround(window_start_relative_to_trigger / dt));
}

CompensationPlayer CompensationExport::player() const {
  return CompensationPlayer(u, trigger, startOffset(), adaptation);
}

nlohmann::json matrixJson(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(row);
  }
  return j;
}

std::string compensationCsv(const CompensationExport& c) {
  std::string s = std::string(kCsvHeader) + "\n";
  s.reserve(static_cast<std::size_t>(c.u.rows()) * 80 + 64);
  for (Eigen::Index k = 0; k < c.u.rows(); ++k)
    s += g17(static_cast<double>(k) * c.dt) + "," + g17(c.u(k, 0)) + "," + g17(c.u(k, 1)) + "," +
         g17(c.u(k, 2)) + "\n";
  return s;
}

nlohmann::json compensationJson(const CompensationExport& c) {
  nlohmann::json j;
  j["format"] = kCompensationFormat;
  j["format_version"] = c.adaptation.enabled ? kCompensationFormatVersionAdapted : kCompensationFormatVersion;
  j["what"] =
      "learned CF-IL-CIC compensation f_GD^c (the force rows of the CIC wrench), one row per control sample, "
      "applied with CicController::setCompensation() from the window start on";
  j["csv"] = "compensation.csv";
  j["columns"] = {"t_from_window_start[s]", "f_x[N]", "f_y[N]", "f_z[N]"};
  j["units"] = {{"force", "N"}, {"time", "s"}, {"trigger_quantity", "m/s"}, {"gains", "N/m"}};
  j["sample_time_s"] = c.dt;
  j["samples"] = c.u.rows();
  j["window_start_relative_to_trigger_s"] = c.window_start_relative_to_trigger;
  j["window_start_relative_to_push_s"] = c.window_start_relative_to_push;
  j["trigger"] = {{"quantity", kTriggerQuantity},
                  {"definition", kTriggerDefinition},
                  {"comparison", ">"},
                  {"threshold_m_per_s", c.trigger.threshold},
                  {"debounce_samples", c.trigger.debounce},
                  {"holdoff_samples", c.trigger.holdoff},
                  {"rearm_quiet_samples", c.trigger.rearm_quiet},
                  {"delay_samples_in_training", c.trigger_delay}};
  j["gains"] = {{"law", c.law},
                {"error_signal", c.error_signal},
                {"lead_samples", c.lead},
                {"gamma", c.gamma},
                {"d_fraction", c.d_fraction},
                {"k_dcm", c.k_dcm},
                {"P_l_N_per_m", matrixJson(c.P)},
                {"D_l_N_per_m", matrixJson(c.D)}};
  j["q_filter"] = {
      {"order", c.q_order},
      {"cutoff_hz", c.q_cutoff},
      {"type", c.q_order > 0 ? "butterworth low-pass, forward-backward (zero phase), zero padding" : "none"}};
  j["model"] = {{"hash", c.model_hash},
                {"hash_definition",
                 "FNV-1a 64 of the canonical text of the PlantParams (ilc/trainer/include/bruce/ilc/"
                 "plant_hash.hpp, docs/ilc.md)"},
                {"plant_file", c.model_plant},
                {"source", c.model_source}};
  j["setup"] = {{"config", c.config},
                {"settle_s", c.trial.settle},
                {"warmup_s", c.trial.warmup},
                {"pre_push_s", c.trial.pre_push},
                {"window_s", c.trial.window},
                {"tail_s", c.trial.tail},
                {"rtol", c.rtol},
                {"cic_integral_held_while_compensated", c.trial.hold_integral}};
  if (c.adaptation.enabled) {
    const Adaptation& a = c.adaptation;
    j["adaptation"] = {{"mode", a.mode == Adaptation::Mode::Rotate ? "rotate" : "project"},
                       {"definition", kAdaptationDefinition},
                       {"baseline_samples", a.baseline_samples},
                       {"estimate_samples", a.estimate_samples},
                       {"reference_rate_change_m_per_s", {a.ref_x, a.ref_y}},
                       {"scale_range", {a.scale_min, a.scale_max}},
                       {"max_angle_rad", a.max_angle},
                       {"series_along_reference_only", a.along_only}};
  }
  j["version"] = c.version;
  j["seed"] = c.seed;
  j["training"] = c.training;
  return j;
}

void writeCompensation(const std::string& dir, const CompensationExport& c) {
  if (c.u.cols() != 3 || c.u.rows() < 1) throw std::invalid_argument("writeCompensation: u must be N x 3");
  if (c.P.rows() != 3 || c.P.cols() != 2 || c.D.rows() != 3 || c.D.cols() != 2)
    throw std::invalid_argument("writeCompensation: gains must be 3 x 2");
  writeFileAtomic(dir + "/compensation.csv", compensationCsv(c));
  writeFileAtomic(dir + "/compensation.json", compensationJson(c).dump(2) + "\n");
}

namespace {

// The JSON of `jpath`, refused when it is a folder, unreadable, not JSON or repeats a key.
nlohmann::json readJsonNoRepeats(const std::string& jpath) {
  refuseFolder(jpath, "a compensation file");
  std::ifstream in(jpath, std::ios::binary);
  if (!in) throw InputError(jpath, "", "cannot read the file");
  nlohmann::json root;
  // nlohmann keeps the last of a repeated key: refuse the file instead (one key set per open object).
  std::vector<std::set<std::string>> open_keys;
  std::string repeated;
  const nlohmann::json::parser_callback_t no_repeats = [&](int, nlohmann::json::parse_event_t ev,
                                                           nlohmann::json& parsed) {
    if (ev == nlohmann::json::parse_event_t::object_start) open_keys.emplace_back();
    if (ev == nlohmann::json::parse_event_t::object_end && !open_keys.empty()) open_keys.pop_back();
    if (ev == nlohmann::json::parse_event_t::key && !open_keys.empty() && repeated.empty() &&
        !open_keys.back().insert(parsed.get<std::string>()).second)
      repeated = parsed.get<std::string>();
    return true;
  };
  try {
    root = nlohmann::json::parse(in, no_repeats);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(jpath, "", std::string("not valid JSON: ") + e.what());
  }
  if (!repeated.empty()) throw InputError(jpath, repeated, "is given twice in one object");
  return root;
}

// The "adaptation" block of format version 2.
Adaptation readAdaptation(const Fields& f, const std::string& jpath) {
  Adaptation a;
  a.enabled = true;
  const std::string mode = f.string("adaptation.mode");
  if (mode != "rotate" && mode != "project")
    throw InputError(jpath, "adaptation.mode", "must be \"rotate\" or \"project\"");
  a.mode = mode == "rotate" ? Adaptation::Mode::Rotate : Adaptation::Mode::Project;
  a.baseline_samples =
      static_cast<int>(f.integer("adaptation.baseline_samples", 1, Adaptation::kMaxBaseline));
  a.estimate_samples = static_cast<int>(f.integer("adaptation.estimate_samples", 0, 1000000));
  const Eigen::Vector2d r = f.pair("adaptation.reference_rate_change_m_per_s");
  const Eigen::Vector2d range = f.pair("adaptation.scale_range");
  a.ref_x = r.x();
  a.ref_y = r.y();
  if (a.ref_x * a.ref_x + a.ref_y * a.ref_y <= 0)
    throw InputError(jpath, "adaptation.reference_rate_change_m_per_s", "must not be zero");
  a.scale_min = range.x();
  a.scale_max = range.y();
  if (!(a.scale_min <= a.scale_max)) throw InputError(jpath, "adaptation.scale_range", "needs min <= max");
  a.max_angle = f.number("adaptation.max_angle_rad");
  if (!(a.max_angle >= 0)) throw InputError(jpath, "adaptation.max_angle_rad", "must be >= 0");
  const nlohmann::json& along = f.at("adaptation.series_along_reference_only");
  if (!along.is_boolean())
    throw InputError(jpath, "adaptation.series_along_reference_only", "must be true or false");
  a.along_only = along.get<bool>();
  return a;
}

// The "setup" block (the trial replayed and the integrator's tolerance), checked against the
// samples `n` of the window.
void readSetup(const Fields& f, const std::string& jpath, long long n, CompensationExport& c) {
  c.config = f.string("setup.config");
  c.trial.settle = f.number("setup.settle_s");
  c.trial.warmup = f.number("setup.warmup_s");
  c.trial.pre_push = f.number("setup.pre_push_s");
  c.trial.window = f.positive("setup.window_s");
  c.trial.tail = f.number("setup.tail_s");
  c.rtol = f.positive("setup.rtol");
  // Optional (exports before it was trained with the integral free).
  c.trial.hold_integral = false;
  if (f.at("setup").contains("cic_integral_held_while_compensated")) {
    const nlohmann::json& h = f.at("setup.cic_integral_held_while_compensated");
    if (!h.is_boolean())
      throw InputError(jpath, "setup.cic_integral_held_while_compensated", "must be true or false");
    c.trial.hold_integral = h.get<bool>();
  }
  if (c.trial.settle < 0 || c.trial.warmup < 0 || c.trial.pre_push < 0 || c.trial.tail < 0.1)
    throw InputError(jpath, "setup", "settle_s, warmup_s, pre_push_s must be >= 0 and tail_s >= 0.1");
  // Upper bounds as for a run configuration (simulation times at most an hour, rtol at most 0.1):
  // a replay of the setup must end.
  for (const auto& [key, v] : {std::pair<const char*, double>{"setup.settle_s", c.trial.settle},
                               {"setup.warmup_s", c.trial.warmup},
                               {"setup.pre_push_s", c.trial.pre_push},
                               {"setup.window_s", c.trial.window},
                               {"setup.tail_s", c.trial.tail}})
    if (v > 3600) throw InputError(jpath, key, "must be at most 3600 s");
  if (c.rtol > 0.1) throw InputError(jpath, "setup.rtol", "must be at most 0.1");
  if (std::abs(c.trial.window / c.dt - static_cast<double>(n)) > 0.5)
    throw InputError(jpath, "setup.window_s", "must be samples x sample_time_s");
}

// Where the export comes from: the model's hash and files, the version, the seed, the training.
void readProvenance(const Fields& f, const std::string& jpath, CompensationExport& c) {
  c.model_hash = f.string("model.hash");
  {
    const std::string& h = c.model_hash;
    bool ok = h.size() == 24 && h.compare(0, 8, "fnv1a64:") == 0;
    for (std::size_t i = 8; ok && i < h.size(); ++i)
      ok = std::isxdigit(static_cast<unsigned char>(h[i])) != 0;
    if (!ok) throw InputError(jpath, "model.hash", "must be \"fnv1a64:\" and 16 hex digits");
  }
  c.model_plant = f.string("model.plant_file");
  c.model_source = f.string("model.source");
  c.version = f.string("version");
  if (c.version.empty()) throw InputError(jpath, "version", "must not be empty");
  {
    const nlohmann::json& s = f.at("seed");
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<long long>() >= 0))
      throw InputError(jpath, "seed", "must be a non-negative integer");
    c.seed = s.get<unsigned long long>();
  }
  c.training = f.at("training");
  if (!c.training.is_object()) throw InputError(jpath, "training", "must be an object");
}

// The `n` x 3 samples of the table `csv_name` beside `jpath` (rows at `dt`), refused row by row.
Eigen::MatrixXd readRows(const std::string& dir, const std::string& csv_name, const std::string& jpath,
                         long long n, double dt) {
  const std::string cpath = dir + "/" + csv_name;
  refuseFolder(cpath, "a compensation table");
  std::ifstream cin(cpath, std::ios::binary);
  if (!cin) throw InputError(cpath, "", "cannot read the file (named by " + jpath + ": 'csv')");
  std::string line;
  if (std::getline(cin, line)) {
    chompCr(line);
    stripUtf8Bom(line);
  }
  if (!cin || line != kCsvHeader)
    throw InputError(cpath, "header", std::string("must be \"") + kCsvHeader + "\"");
  // Rows are collected as they come (not sized from 'samples' up front, which the file could set
  // to a huge number) and counted against it.
  std::vector<double> rows_read;
  long long k = 0;
  static const char* const names[4] = {"t_from_window_start[s]", "f_x[N]", "f_y[N]", "f_z[N]"};
  while (std::getline(cin, line)) {
    chompCr(line);
    if (line.empty()) continue;
    const std::string where = "row " + std::to_string(k + 1);
    if (k >= n)
      throw InputError(cpath, where, "more rows than 'samples' (" + std::to_string(n) + ") in " + jpath);
    double v[4];
    std::size_t pos = 0;
    for (int col = 0; col < 4; ++col) {
      const std::size_t comma = line.find(',', pos);
      if ((col < 3) != (comma != std::string::npos))
        throw InputError(cpath, where, "must have 4 comma-separated columns");
      const std::string cell = line.substr(pos, col < 3 ? comma - pos : std::string::npos);
      if (!parseDouble(cell, v[col]))
        throw InputError(cpath, where + ", " + names[col], "not a finite number: '" + cell + "'");
      pos = comma + 1;
    }
    const double t = static_cast<double>(k) * dt;
    if (std::abs(v[0] - t) > 1e-9 * std::max(1.0, std::abs(t)))
      throw InputError(cpath, where + ", " + names[0], "must be row index x sample_time_s (" + g17(t) + ")");
    rows_read.insert(rows_read.end(), {v[1], v[2], v[3]});
    ++k;
  }
  if (k != n)
    throw InputError(cpath, "",
                     std::to_string(k) + " rows, but 'samples' in " + jpath + " says " + std::to_string(n));
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(rows_read.data(), n, 3);
}

}  // namespace

CompensationExport readCompensation(const std::string& dir) {
  const std::string jpath = dir + "/compensation.json";
  const nlohmann::json root = readJsonNoRepeats(jpath);
  const Fields f(root, jpath);
  if (f.string("format") != kCompensationFormat)
    throw InputError(jpath, "format", std::string("must be \"") + kCompensationFormat + "\"");
  const long long version = f.integer("format_version", 1, 1000);
  if (version != kCompensationFormatVersion && version != kCompensationFormatVersionAdapted)
    throw InputError(jpath, "format_version", "unsupported (this build reads versions 1 and 2)");
  if ((version == kCompensationFormatVersionAdapted) != root.contains("adaptation"))
    throw InputError(jpath, "adaptation",
                     version == kCompensationFormatVersionAdapted ? "missing (format_version 2 has it)"
                                                                  : "only format_version 2 has it");
  if (f.string("units.force") != "N") throw InputError(jpath, "units.force", "must be \"N\"");
  if (f.string("units.time") != "s") throw InputError(jpath, "units.time", "must be \"s\"");
  if (f.string("units.trigger_quantity") != "m/s")
    throw InputError(jpath, "units.trigger_quantity", "must be \"m/s\"");
  CompensationExport c;
  c.dt = f.positive("sample_time_s");
  const long long n = f.integer("samples", 1, 100000000);
  c.window_start_relative_to_trigger = f.number("window_start_relative_to_trigger_s");
  const double off = c.window_start_relative_to_trigger / c.dt;
  if (std::abs(off - std::round(off)) > 1e-6)
    throw InputError(jpath, "window_start_relative_to_trigger_s", "must be a multiple of sample_time_s");
  c.window_start_relative_to_push = f.number("window_start_relative_to_push_s");
  if (f.string("trigger.quantity") != kTriggerQuantity)
    throw InputError(jpath, "trigger.quantity", std::string("must be \"") + kTriggerQuantity + "\"");
  if (f.string("trigger.comparison") != ">") throw InputError(jpath, "trigger.comparison", "must be \">\"");
  c.trigger.threshold = f.number("trigger.threshold_m_per_s");
  if (!(c.trigger.threshold >= 0)) throw InputError(jpath, "trigger.threshold_m_per_s", "must be >= 0");
  c.trigger.debounce = static_cast<int>(f.integer("trigger.debounce_samples", 1, 1000000));
  c.trigger.holdoff = static_cast<int>(f.integer("trigger.holdoff_samples", 0, 100000000));
  c.trigger.rearm_quiet = static_cast<int>(f.integer("trigger.rearm_quiet_samples", 1, 1000000));
  c.trigger_delay = static_cast<int>(f.integer("trigger.delay_samples_in_training", 0, 1000000));
  if (version == kCompensationFormatVersionAdapted) c.adaptation = readAdaptation(f, jpath);
  c.law = f.string("gains.law");
  c.error_signal = f.string("gains.error_signal");
  c.lead = static_cast<int>(f.integer("gains.lead_samples", 0, 1000000));
  c.gamma = f.number("gains.gamma");
  c.d_fraction = f.number("gains.d_fraction");
  c.k_dcm = f.number("gains.k_dcm");
  c.P = f.matrix("gains.P_l_N_per_m", 3, 2);
  c.D = f.matrix("gains.D_l_N_per_m", 3, 2);
  c.q_order = static_cast<int>(f.integer("q_filter.order", 0, 8));
  c.q_cutoff = f.number("q_filter.cutoff_hz");
  readSetup(f, jpath, n, c);
  readProvenance(f, jpath, c);
  const std::string csv_name = f.string("csv");
  if (csv_name.empty() || csv_name.find('/') != std::string::npos)
    throw InputError(jpath, "csv", "must be a file name in the same folder");

  c.u = readRows(dir, csv_name, jpath, n, c.dt);
  return c;
}

}  // namespace bruce::ilc
