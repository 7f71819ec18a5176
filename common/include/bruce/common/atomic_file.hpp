#pragma once
// Write a whole file atomically: into PATH.tmp.PID, then rename over PATH, so a reader never sees
// a partial file and a failed write leaves no output. Errors are InputError naming the file.
#include "bruce/common/error.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace bruce {

/// The whole content of a file ("" when it cannot be opened: callers that must tell the two apart
/// check std::filesystem::exists first).
inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string s;
  if (!in) return s;
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  if (n > 0) {
    s.resize(static_cast<std::size_t>(n));
    in.seekg(0);
    in.read(&s[0], n);
    s.resize(static_cast<std::size_t>(in.gcount()));
  }
  return s;
}

inline void writeFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path, "", "cannot write the file");
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path, "", "write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "", "cannot rename the temporary file into place");
  }
}

}  // namespace bruce
