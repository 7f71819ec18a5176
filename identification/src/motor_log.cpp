#include "bruce/identification/motor_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace bruce::identification {

const std::vector<std::string>& knownUnits() {
  static const std::vector<std::string> u = {"s", "rad",  "rad/s", "rad/s^2", "N m", "A",
                                             "V", "degC", "m",     "m/s",     "N",   "-"};
  return u;
}

const JointSeries* MotorLog::find(const std::string& joint) const {
  for (const auto& j : joints)
    if (j.name == joint) return &j;
  return nullptr;
}

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

bool startsWith(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

}  // namespace

MotorLog motorLogFromTable(const LogTable& t) {
  const std::string& f = t.source;
  MotorLog log;
  log.source = f;
  for (const std::string& c : t.comments) {
    const auto colon = c.find(':');
    if (colon == std::string::npos) continue;  // free-text comment
    log.meta[trim(c.substr(0, colon))] = trim(c.substr(colon + 1));
  }
  if (auto it = log.meta.find("onboard_filter"); it != log.meta.end()) {
    char* end = nullptr;
    const double a = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0' || !(a > 0 && a <= 1))
      throw InputError(f, "# onboard_filter",
                       "must be a number in (0, 1] (weight of the raw sample), got '" + it->second + "'");
    log.filter_alpha = a;
  }
  // Units: every column known; joint columns the right one.
  struct Kind {
    const char* prefix;
    const char* unit;
  };
  static const Kind kinds[] = {
      {"theta_", "rad"}, {"dtheta_", "rad/s"}, {"tau_", "N m"}, {"q_", "rad"}, {"dq_", "rad/s"}};
  const auto& ku = knownUnits();
  std::vector<std::string> joint_order;
  for (std::size_t c = 0; c < t.names.size(); ++c) {
    const std::string& n = t.names[c];
    const std::string& u = t.units[c];
    if (std::find(ku.begin(), ku.end(), u) == ku.end())
      throw InputError(f, n,
                       "unknown unit '" + u + "' (known: s, rad, rad/s, N m, A, V, degC, m, m/s, N, -)");
    for (const Kind& k : kinds)
      if (startsWith(n, k.prefix) && n.size() > std::string(k.prefix).size()) {
        if (u != k.unit) throw InputError(f, n, std::string("unit must be ") + k.unit + ", got '" + u + "'");
        if (std::string(k.prefix) == "theta_") joint_order.push_back(n.substr(6));
      }
    if (std::count(t.names.begin(), t.names.end(), n) > 1) throw InputError(f, n, "column appears twice");
  }
  const int tc = t.column("time");
  if (tc < 0) throw InputError(f, "time", "required column is missing");
  log.time = t.data.col(tc);
  const Eigen::Index rows = t.data.rows();
  // Sets per joint: any joint column names a joint, which then needs theta, dtheta, tau.
  std::vector<std::string> named;
  for (const std::string& n : t.names)
    for (const Kind& k : kinds)
      if (startsWith(n, k.prefix) && n.size() > std::string(k.prefix).size()) {
        const std::string j = n.substr(std::string(k.prefix).size());
        if (std::find(named.begin(), named.end(), j) == named.end()) named.push_back(j);
      }
  if (named.empty())
    throw InputError(f, "theta_<joint>",
                     "no joint columns (need theta_J[rad], dtheta_J[rad/s], tau_J[N m] per joint)");
  for (const std::string& j : named) {
    for (const char* req : {"theta_", "dtheta_", "tau_"})
      if (t.column(req + j) < 0)
        throw InputError(
            f, req + j,
            "required column is missing (joint '" + j + "' needs theta_, dtheta_ and tau_ columns)");
    const bool hq = t.column("q_" + j) >= 0, hdq = t.column("dq_" + j) >= 0;
    if (hq != hdq)
      throw InputError(f, (hq ? "dq_" : "q_") + j,
                       "required column is missing (link-side columns come as a pair q_, dq_)");
  }
  for (const std::string& j : joint_order) {
    JointSeries s;
    s.name = j;
    s.theta = t.data.col(t.column("theta_" + j));
    s.dtheta = t.data.col(t.column("dtheta_" + j));
    s.tau = t.data.col(t.column("tau_" + j));
    if (t.column("q_" + j) >= 0) {
      s.has_link = true;
      s.q = t.data.col(t.column("q_" + j));
      s.dq = t.data.col(t.column("dq_" + j));
      // A link stream at a lower rate or with dropped samples: missing cells (NaN), q and dq together.
      long valid = 0;
      for (Eigen::Index r = 0; r < rows; ++r) {
        if (std::isnan(s.q[r]) != std::isnan(s.dq[r]))
          throw InputError(f, (std::isnan(s.q[r]) ? "q_" : "dq_") + j,
                           "row " + std::to_string(r + 1) +
                               ": missing while its pair is present (q_ and dq_ are sampled together)");
        if (!std::isnan(s.q[r])) ++valid;
      }
      if (valid == 0) throw InputError(f, "q_" + j, "has no samples (every cell is missing)");
      s.link_samples = valid;
    }
    log.joints.push_back(std::move(s));
  }
  // Sampling: one nominal period (the on-board filter runs once a sample) with timestamp jitter
  // up to 25 % of it (the fit integrates each sample over its own step).
  log.dt = (log.time(rows - 1) - log.time(0)) / static_cast<double>(rows - 1);
  for (Eigen::Index r = 1; r < rows; ++r) {
    const double d = log.time(r) - log.time(r - 1);
    log.max_jitter = std::max(log.max_jitter, std::abs(d - log.dt) / log.dt);
    if (std::abs(d - log.dt) > kMaxJitter * log.dt)
      throw InputError(f, "time",
                       "row " + std::to_string(r + 1) + ": step " + std::to_string(d) +
                           " s differs from the mean period " + std::to_string(log.dt) + " s by more than " +
                           std::to_string(static_cast<int>(100 * kMaxJitter)) + " % (jitter allowed)");
  }
  return log;
}

MotorLog readMotorLog(const std::string& path) {
  LogReadOptions o;
  o.missing_allowed = {"q_", "dq_"};
  return motorLogFromTable(readLogCsv(path, o));
}

}  // namespace bruce::identification
