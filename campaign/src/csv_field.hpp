#pragma once
// One CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
#include <string>

namespace bruce::campaign {

inline std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

}  // namespace bruce::campaign
