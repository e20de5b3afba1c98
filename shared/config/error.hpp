#pragma once
// The one error type for bad configuration input (YAML, URDF, board and camera files).
// Its message names file, line where known, key and reason, e.g.
//   demo.yaml:12: cameras[2].position: expected 3 numbers, got 2
#include <stdexcept>
#include <string>

namespace vigil::config {

class Error : public std::runtime_error {
 public:
  Error(std::string file, int line, std::string key, std::string reason)
      : std::runtime_error(format(file, line, key, reason)),
        file_(std::move(file)),
        line_(line),
        key_(std::move(key)),
        reason_(std::move(reason)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0 when unknown
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& reason) {
    std::string s = file;
    if (line > 0) {
      s += ':';
      s += std::to_string(line);
    }
    s += ": ";
    if (!key.empty()) s += key + ": ";
    return s + reason;
  }
  std::string file_;
  int line_;
  std::string key_;
  std::string reason_;
};

}  // namespace vigil::config
