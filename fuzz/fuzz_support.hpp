#pragma once
// Shared by the libFuzzer harnesses: the readers take file paths, so each input is written to a
// private scratch file first. A reader may answer bad input only with bruce::InputError; any other
// exception escaping it is a finding (abort), as are the crashes ASan/UBSan report.
#include "bruce/common/error.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

namespace bruce::fuzz {

/// A scratch folder private to this process, removed at exit. (Held in a string that is never
/// destroyed, so the exit handler can still read it after static destructors ran.)
inline const std::string& scratchDir() {
  static const std::string* const dir = [] {
    const char* base = std::getenv("TMPDIR");
    auto* d = new std::string(std::string(base && *base ? base : "/tmp") + "/bruce-fuzz-" +
                              std::to_string(::getpid()));
    std::filesystem::create_directories(*d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratchDir(), ec);
    });
    return d;
  }();
  return *dir;
}

inline std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
  return path;
}

/// Run one reader call: InputError is the promised answer to bad input; anything else aborts with
/// the exception's message so libFuzzer records the input.
template <class F>
void expectInputErrorOnly(F&& f) {
  try {
    f();
  } catch (const bruce::InputError&) {
    // the promised answer
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception other than InputError escaped: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: a non-standard exception escaped\n");
    std::abort();
  }
}

}  // namespace bruce::fuzz
