#pragma once
// Strict YAML reading: every key is typed and range-checked, unknown keys are errors, and every
// message names the file and the full key path ("push.duration"). Defaults live with the struct
// the value lands in; call sites pass that struct's current value as the default.
#include "bruce/common/error.hpp"

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace bruce {

class YamlMap {
 public:
  /// Parse a whole file; throws InputError on a syntax error or a non-map top level.
  static YamlMap loadFile(const std::string& path);
  YamlMap(YAML::Node node, std::string file, std::string path);

  bool has(const std::string& key) const;
  double number(const std::string& key, double def, double lo = -std::numeric_limits<double>::infinity(),
                double hi = std::numeric_limits<double>::infinity());
  /// Like number() but the value must be > lo (strict) and <= hi.
  double positive(const std::string& key, double def, double hi = std::numeric_limits<double>::infinity());
  long integer(const std::string& key, long def, long lo, long hi);
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key, const std::string& def,
                     const std::vector<std::string>& allowed = {});
  Eigen::VectorXd vector(const std::string& key, const Eigen::VectorXd& def, int size = -1);
  Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& def);
  std::vector<std::string> stringList(const std::string& key, const std::vector<std::string>& def);
  /// A required nested map.
  YamlMap map(const std::string& key);
  std::optional<YamlMap> optionalMap(const std::string& key);
  /// Keys of this map, in file order.
  std::vector<std::string> keys() const;
  /// Error on any key not read so far.
  void finish() const;

  const std::string& file() const { return file_; }
  std::string keyPath(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
  const YAML::Node get(const std::string& key);
};

}  // namespace bruce
