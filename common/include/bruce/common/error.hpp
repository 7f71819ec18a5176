#pragma once
// One error type for bad input: it names the file and the field, so every front end can print a
// single clear sentence and exit non-zero.
#include <stdexcept>
#include <string>

namespace bruce {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, const std::string& what)
      : std::runtime_error(compose(file, field, what)), file_(std::move(file)), field_(std::move(field)) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  static std::string compose(const std::string& file, const std::string& field, const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!field.empty()) s += ": '" + field + "'";
    return s + ": " + what;
  }
  std::string file_;
  std::string field_;
};

}  // namespace bruce
