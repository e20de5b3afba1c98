#pragma once
// Reading YAML configuration so that every problem is a config::Error naming file, line, key path
// and reason, e.g.
//   demo.yaml:12: cameras[2].position: expected 3 numbers, got 2
//
// Conventions for every Vigil configuration file (scenario, board, camera, gateway):
// - SI units only: metres, seconds, radians. Where a key could be read in another unit its name
//   carries the unit (duration_s, period_s, fps, speed_mps); readers declare the admissible range
//   of every number, so a duration is > 0 or >= 0 and never negative.
// - Unknown keys are errors: a typo must not silently fall back to a default. So are duplicate
//   keys in one mapping (YAML forbids them, yaml-cpp keeps the first).
// - Numbers are plain scalars: `5`, `-0.25`, `1e-3`. A quoted "5" is a string, and .inf/.nan are
//   rejected: no configuration value is infinite or undefined.
// - A document is exactly one YAML document whose root is a mapping.
//
// Usage:
//   auto root = config::YamlNode::load_file(path);
//   root.expect_keys({"duration_s", "cameras"});
//   double d = root.get("duration_s").as_number(config::Range::positive());
//   for (const auto& cam : root.get("cameras").items(1)) { ... }
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <yaml-cpp/node/node.h>
#include <Eigen/Core>

#include "shared/config/error.hpp"

namespace vigil::config {

// Admissible interval of a number. Describes itself for error messages ("> 0", "in [0, 5]").
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // min itself excluded
  bool max_open = false;  // max itself excluded

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return at_least(0.0); }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }

  bool contains(double v) const;
  std::string describe() const;
};

// Shortest round-trip decimal form of a number, for messages ("0.1", "-2", "1e-07").
std::string format_number(double v);

// One node of a parsed document together with where it came from: the source name, its key
// path from the root ("cameras[2].position") and its 1-based line (0 when unknown). Cheap to
// copy (the YAML tree is shared). All accessors throw config::Error on a mismatch.
class YamlNode {
 public:
  // Reads and parses a file. Errors: unreadable file, YAML syntax error (with line), more than one
  // document. The error's file is `path` as given.
  static YamlNode load_file(const std::string& path);
  // Parses text; `source_name` stands for the file in messages.
  static YamlNode parse(const std::string& text, const std::string& source_name);

  const std::string& source() const { return *source_; }
  const std::string& path() const { return path_; }
  int line() const { return line_; }

  bool is_null() const;
  bool is_scalar() const;
  bool is_sequence() const;
  bool is_map() const;

  // --- mappings -------------------------------------------------------------------------------
  // This must be a mapping whose keys are all in `allowed` (scalar keys, each once). An unknown
  // key is reported at its own line with the closest allowed key as a suggestion.
  void expect_keys(std::initializer_list<std::string_view> allowed) const;
  void expect_keys(std::span<const std::string_view> allowed) const;
  bool has(std::string_view key) const;
  // Required member: error "missing required key" at this mapping's line when absent.
  YamlNode get(std::string_view key) const;
  // Optional member: nullopt when absent (a present key with an empty value is not absent).
  std::optional<YamlNode> find(std::string_view key) const;

  // --- sequences ------------------------------------------------------------------------------
  std::size_t size() const;  // this must be a sequence
  YamlNode operator[](std::size_t i) const;
  // The items of a sequence of min_count..max_count items.
  std::vector<YamlNode> items(
      std::size_t min_count = 0,
      std::size_t max_count = std::numeric_limits<std::size_t>::max()) const;

  // --- scalars --------------------------------------------------------------------------------
  double as_number(const Range& range = {}) const;  // finite, within range
  std::int64_t as_integer(std::int64_t min = std::numeric_limits<std::int64_t>::min(),
                          std::int64_t max = std::numeric_limits<std::int64_t>::max()) const;
  std::uint64_t as_unsigned() const;  // 0 .. 2^64 - 1
  bool as_bool() const;               // true | false
  std::string as_string() const;      // any scalar, plain or quoted
  // One of a fixed set of names; returns its index in `names`.
  std::size_t as_choice(std::span<const std::string_view> names) const;
  template <class E>
  E as_enum(std::initializer_list<std::pair<std::string_view, E>> choices) const;
  // A sequence of exactly out.size() numbers, each within range.
  void as_numbers(std::span<double> out, const Range& range = {}) const;
  std::vector<double> as_numbers(std::size_t count, const Range& range = {}) const;
  Eigen::Vector3d as_vec3(const Range& range = {}) const;
  // The members min and max of this mapping (a box), each a vec3 within range, with max > min on
  // every axis (else an error at max naming the axis). Other members are the caller's business.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> as_min_max(const Range& range = {}) const;

  // Shorthands for optional numeric/boolean members.
  double number_or(std::string_view key, double fallback, const Range& range = {}) const;
  bool bool_or(std::string_view key, bool fallback) const;

  // Throws config::Error at this node: "<source>:<line>: <path>: <reason>".
  [[noreturn]] void fail(const std::string& reason) const;
  // Same, for a member key of this mapping that is (or should be) there.
  [[noreturn]] void fail_member(std::string_view key, const std::string& reason) const;

 private:
  YamlNode(std::shared_ptr<const std::string> source, YAML::Node node, std::string path, int line)
      : source_(std::move(source)), node_(std::move(node)), path_(std::move(path)), line_(line) {}
  static YamlNode from_document(const std::string& text, const std::string& source_name);
  std::string member_path(std::string_view key) const;
  void require_map() const;
  void require_sequence() const;
  const std::string& plain_scalar(const char* expected) const;

  std::shared_ptr<const std::string> source_;
  YAML::Node node_;
  std::string path_;
  int line_ = 0;
};

// A plain identifier (camera ids, object ids: they name folders of a recording and appear in log
// lines): 1..max_length characters of A-Z a-z 0-9 _ -, starting with a letter or digit. Throws
// config::Error at n otherwise, calling it `what` ("id", "camera id").
std::string parse_plain_id(const YamlNode& n, std::size_t max_length, std::string_view what);

template <class E>
E YamlNode::as_enum(std::initializer_list<std::pair<std::string_view, E>> choices) const {
  std::vector<std::string_view> names;
  names.reserve(choices.size());
  for (const auto& c : choices)
    names.push_back(c.first);
  return (choices.begin() + static_cast<std::ptrdiff_t>(as_choice(names)))->second;
}

}  // namespace vigil::config
