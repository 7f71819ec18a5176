#pragma once
// Small helpers shared by the file readers: a path that is a folder gets one InputError
// naming it before any stream reads it, and text lines are taken alike whatever the editor wrote
// (a UTF-8 byte-order mark on the first line, CRLF line endings).
#include "bruce/common/error.hpp"

#include <filesystem>
#include <string>

namespace bruce {

/// Throws InputError(path) when path names a folder (a stream opens a folder, then fails on the
/// first read with a message that names no file). `what` says what the file is for ("the log").
/// A missing file is left to the caller's own "cannot open" message.
inline void refuseFolder(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "is a folder, not " + what);
}

/// Remove a trailing '\r' (CRLF line endings) from a line read with std::getline.
inline void chompCr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

/// Remove a UTF-8 byte-order mark from the start of the first line.
inline void stripUtf8Bom(std::string& line) {
  if (line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
}

}  // namespace bruce
