#include "bruce/common/yaml_reader.hpp"

#include "bruce/common/input_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace bruce {

YamlMap YamlMap::loadFile(const std::string& path) {
  refuseFolder(path, "the YAML file");
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the file");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << "not valid YAML (line " << e.mark.line + 1 << ", column " << e.mark.column + 1 << "): " << e.msg;
    throw InputError(path, "", os.str());
  }
  if (!root.IsMap()) throw InputError(path, "", "the top level must be a map of keys");
  return YamlMap(root, path, "");
}

YamlMap::YamlMap(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) throw InputError(file_, path_, "must be a map of keys");
  // yaml-cpp keeps every entry of a repeated key and node[key] answers the first: refuse the file.
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) throw InputError(file_, path_, "keys must be plain names");
    if (!seen.insert(kv.first.Scalar()).second)
      throw InputError(file_, keyPath(kv.first.Scalar()),
                       "is given twice (line " + std::to_string(kv.first.Mark().line + 1) + ")");
  }
}

std::string YamlMap::keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void YamlMap::fail(const std::string& key, const std::string& what) const {
  throw InputError(file_, keyPath(key), what);
}

bool YamlMap::has(const std::string& key) const { return static_cast<bool>(node_[key]); }

const YAML::Node YamlMap::get(const std::string& key) {
  used_.insert(key);
  return node_[key];
}

static double parseNumber(const YAML::Node& n, const YamlMap& m, const std::string& key) {
  if (!n.IsScalar()) m.fail(key, "must be a number");
  const std::string s = n.Scalar();
  // yaml-cpp accepts .inf/.nan; physical parameters must be finite.
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    m.fail(key, "must be a number, got '" + s + "'");
  }
  if (!std::isfinite(v)) m.fail(key, "must be a finite number, got '" + s + "'");
  return v;
}

static std::string fmtNum(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

double YamlMap::number(const std::string& key, double def, double lo, double hi) {
  const YAML::Node n = get(key);
  if (!n) return def;
  const double v = parseNumber(n, *this, key);
  if (v < lo || v > hi) fail(key, "must be in [" + fmtNum(lo) + ", " + fmtNum(hi) + "], got " + fmtNum(v));
  return v;
}

double YamlMap::positive(const std::string& key, double def, double hi) {
  const YAML::Node n = get(key);
  if (!n) return def;
  const double v = parseNumber(n, *this, key);
  if (!(v > 0)) fail(key, "must be positive, got " + fmtNum(v));
  if (v > hi) fail(key, "must be at most " + fmtNum(hi) + ", got " + fmtNum(v));
  return v;
}

long YamlMap::integer(const std::string& key, long def, long lo, long hi) {
  const YAML::Node n = get(key);
  if (!n) return def;
  long v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    v = n.as<long>();
  } catch (const YAML::Exception&) {
    fail(key, "must be an integer");
  }
  if (v < lo || v > hi)
    fail(key,
         "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  return v;
}

bool YamlMap::boolean(const std::string& key, bool def) {
  const YAML::Node n = get(key);
  if (!n) return def;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "must be true or false");
  }
}

std::string YamlMap::string(const std::string& key, const std::string& def,
                            const std::vector<std::string>& allowed) {
  const YAML::Node n = get(key);
  if (!n) return def;
  if (!n.IsScalar()) fail(key, "must be a string");
  std::string v = n.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == v;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, "must be one of {" + list + "}, got '" + v + "'");
  }
  return v;
}

Eigen::VectorXd YamlMap::vector(const std::string& key, const Eigen::VectorXd& def, int size) {
  const YAML::Node n = get(key);
  if (!n) return def;
  if (!n.IsSequence()) fail(key, "must be a list of numbers");
  if (size >= 0 && static_cast<int>(n.size()) != size)
    fail(key, "must have " + std::to_string(size) + " entries, got " + std::to_string(n.size()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = parseNumber(n[i], *this, key + "[" + std::to_string(i) + "]");
  return v;
}

Eigen::Vector3d YamlMap::vec3(const std::string& key, const Eigen::Vector3d& def) {
  return vector(key, def, 3);
}

std::vector<std::string> YamlMap::stringList(const std::string& key, const std::vector<std::string>& def) {
  const YAML::Node n = get(key);
  if (!n) return def;
  if (!n.IsSequence()) fail(key, "must be a list of names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) fail(key + "[" + std::to_string(i) + "]", "must be a name");
    out.push_back(n[i].Scalar());
  }
  return out;
}

YamlMap YamlMap::map(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n) fail(key, "is required");
  if (!n.IsMap()) fail(key, "must be a map of keys");
  return YamlMap(n, file_, keyPath(key));
}

std::optional<YamlMap> YamlMap::optionalMap(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) fail(key, "must be a map of keys");
  return YamlMap(n, file_, keyPath(key));
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> k;
  for (const auto& kv : node_) k.push_back(kv.first.Scalar());
  return k;
}

void YamlMap::finish() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!used_.count(k)) fail(k, "unknown key");
  }
}

}  // namespace bruce
