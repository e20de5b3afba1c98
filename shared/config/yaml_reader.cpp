#include "shared/config/yaml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <yaml-cpp/yaml.h>

namespace vigil::config {
namespace {

// yaml-cpp marks are 0-based and "null" (-1) for nodes it did not read from text.
int line_of(const YAML::Mark& m) {
  return m.is_null() ? 0 : m.line + 1;
}

std::string quoted(const std::string& s) {
  constexpr std::size_t kMax = 40;  // keep messages one line even for a pasted blob
  std::string shown = s.size() > kMax ? s.substr(0, kMax) + "..." : s;
  return "'" + shown + "'";
}

bool is_quoted(const YAML::Node& n) {
  return n.Tag() == "!";
}

// What a node is, for "expected X, got Y" messages.
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      return is_quoted(n) ? "the quoted string " + quoted(n.Scalar()) : quoted(n.Scalar());
    case YAML::NodeType::Sequence:
      return "a sequence of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing (empty value)";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string join(std::span<const std::string_view> names, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += sep;
    s += names[i];
  }
  return s;
}

// YAML allows an explicit '+' sign; from_chars does not.
std::string_view strip_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  return s;
}

}  // namespace

// --- Range -----------------------------------------------------------------------------------

bool Range::contains(double v) const {
  const bool lo_ok = min_open ? v > min : v >= min;
  const bool hi_ok = max_open ? v < max : v <= max;
  return lo_ok && hi_ok;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(min);
  const bool has_hi = std::isfinite(max);
  if (has_lo && has_hi) {
    return std::string("in ") + (min_open ? "(" : "[") + format_number(min) + ", " +
           format_number(max) + (max_open ? ")" : "]");
  }
  if (has_lo) return (min_open ? "> " : ">= ") + format_number(min);
  if (has_hi) return (max_open ? "< " : "<= ") + format_number(max);
  return "a finite number";
}

std::string parse_plain_id(const YamlNode& n, std::size_t max_length, std::string_view what) {
  const std::string id = n.as_string();
  bool ok =
      !id.empty() && id.size() <= max_length && std::isalnum(static_cast<unsigned char>(id[0]));
  for (const char c : id) {
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  }
  if (!ok) {
    n.fail("'" + id + "' is not a valid " + std::string(what) + " (1.." +
           std::to_string(max_length) +
           " characters A-Z a-z 0-9 _ -, starting with a letter or digit)");
  }
  return id;
}

std::string format_number(double v) {
  // Shortest round-trip digits; plain notation in the range people write by hand (1000000, not
  // 1e+06), scientific outside it.
  char buf[64];
  const double a = std::abs(v);
  const bool plain = a == 0.0 || (a >= 1e-4 && a < 1e15);
  const auto r = plain ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                       : std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  return std::string(buf, r.ptr);
}

// --- loading ---------------------------------------------------------------------------------

YamlNode YamlNode::load_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path, 0, "", "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, 0, "", std::string("cannot open file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(path, 0, "", std::string("cannot read file: ") + std::strerror(errno));
  return from_document(text.str(), path);
}

YamlNode YamlNode::parse(const std::string& text, const std::string& source_name) {
  return from_document(text, source_name);
}

YamlNode YamlNode::from_document(const std::string& text, const std::string& source_name) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw Error(source_name, line_of(e.mark), "", "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    throw Error(source_name, 0, "",
                "expected one YAML document, got " + std::to_string(docs.size()));
  }
  if (docs.empty() || docs[0].IsNull()) {
    throw Error(source_name, 0, "", "empty document (expected a mapping of keys)");
  }
  auto source = std::make_shared<const std::string>(source_name);
  // No line for the root: "missing required key" at the top level has no place in the text.
  YamlNode root(std::move(source), docs[0], "", 0);
  if (!root.is_map())
    root.fail("expected a mapping of keys at the top level, got " + describe(docs[0]));
  return root;
}

// --- structure -------------------------------------------------------------------------------

bool YamlNode::is_null() const {
  return !node_.IsDefined() || node_.IsNull();
}
bool YamlNode::is_scalar() const {
  return node_.IsScalar();
}
bool YamlNode::is_sequence() const {
  return node_.IsSequence();
}
bool YamlNode::is_map() const {
  return node_.IsMap();
}

void YamlNode::fail(const std::string& reason) const {
  throw Error(*source_, line_, path_, reason);
}

void YamlNode::fail_member(std::string_view key, const std::string& reason) const {
  int line = line_;
  if (node_.IsMap()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.IsScalar() && it->first.Scalar() == key) {
        line = line_of(it->first.Mark());
        break;
      }
    }
  }
  throw Error(*source_, line, member_path(key), reason);
}

std::string YamlNode::member_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void YamlNode::require_map() const {
  if (!node_.IsMap()) fail("expected a mapping of keys, got " + describe(node_));
}

void YamlNode::require_sequence() const {
  if (!node_.IsSequence()) fail("expected a sequence, got " + describe(node_));
}

void YamlNode::expect_keys(std::initializer_list<std::string_view> allowed) const {
  expect_keys(std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

void YamlNode::expect_keys(std::span<const std::string_view> allowed) const {
  require_map();
  std::vector<std::pair<std::string, int>> seen;  // key, line: for duplicate detection
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const int key_line = line_of(it->first.Mark());
    if (!it->first.IsScalar()) {
      throw Error(*source_, key_line, path_,
                  "keys must be plain names, got " + describe(it->first));
    }
    const std::string& key = it->first.Scalar();
    for (const auto& [name, line] : seen) {
      if (name == key) {
        throw Error(*source_, key_line, member_path(key),
                    "duplicate key (first given at line " + std::to_string(line) + ")");
      }
    }
    seen.emplace_back(key, key_line);
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;

    // A typo is the likely cause: suggest the closest allowed key when it is close.
    std::string_view best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (const auto& a : allowed) {
      const std::size_t d = edit_distance(key, a);
      if (d < best_d) {
        best_d = d;
        best = a;
      }
    }
    const std::string reason = (best_d <= 2 && best_d < key.size())
                                   ? "unknown key (did you mean '" + std::string(best) + "'?)"
                                   : "unknown key (allowed here: " + join(allowed, ", ") + ")";
    throw Error(*source_, key_line, member_path(key), reason);
  }
}

std::optional<YamlNode> YamlNode::find(std::string_view key) const {
  require_map();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      // The key's line, not the value's: an empty value's mark points at the next token.
      return YamlNode(source_, it->second, member_path(key), line_of(it->first.Mark()));
    }
  }
  return std::nullopt;
}

bool YamlNode::has(std::string_view key) const {
  return find(key).has_value();
}

YamlNode YamlNode::get(std::string_view key) const {
  if (auto n = find(key)) return *n;
  throw Error(*source_, line_, member_path(key), "missing required key");
}

std::size_t YamlNode::size() const {
  require_sequence();
  return node_.size();
}

YamlNode YamlNode::operator[](std::size_t i) const {
  require_sequence();
  if (i >= node_.size()) {
    fail("index " + std::to_string(i) + " out of range (" + std::to_string(node_.size()) +
         " items)");
  }
  const YAML::Node item = node_[i];
  const int item_line = item.IsNull() ? line_ : line_of(item.Mark());
  return YamlNode(source_, item, path_ + "[" + std::to_string(i) + "]",
                  item_line > 0 ? item_line : line_);
}

std::vector<YamlNode> YamlNode::items(std::size_t min_count, std::size_t max_count) const {
  const std::size_t n = size();
  if (n < min_count || n > max_count) {
    const std::size_t bound = n < min_count ? min_count : max_count;
    std::string want = std::to_string(bound) + (bound == 1 ? " item" : " items");
    if (min_count != max_count) want = (n < min_count ? "at least " : "at most ") + want;
    fail("expected " + want + ", got " + std::to_string(n));
  }
  std::vector<YamlNode> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    out.push_back((*this)[i]);
  return out;
}

// --- scalars ---------------------------------------------------------------------------------

const std::string& YamlNode::plain_scalar(const char* expected) const {
  // Quoted or tagged scalars are strings by YAML's rules, never numbers or booleans.
  if (!node_.IsScalar() || node_.Tag() != "?") {
    fail(std::string("expected ") + expected + ", got " + describe(node_));
  }
  return node_.Scalar();
}

double YamlNode::as_number(const Range& range) const {
  const std::string& s = plain_scalar("a number");
  const std::string_view v = strip_plus(s);
  double x = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec == std::errc::result_out_of_range) fail("number out of range: " + quoted(s));
  if (ec != std::errc() || end != v.data() + v.size()) fail("expected a number, got " + quoted(s));
  if (!std::isfinite(x)) fail("expected a finite number, got " + quoted(s));
  if (!range.contains(x)) fail("must be " + range.describe() + ", got " + format_number(x));
  return x;
}

std::int64_t YamlNode::as_integer(std::int64_t min, std::int64_t max) const {
  const std::string& s = plain_scalar("an integer");
  const std::string_view v = strip_plus(s);
  std::int64_t x = 0;
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec == std::errc::result_out_of_range) fail("integer out of range: " + quoted(s));
  if (ec != std::errc() || end != v.data() + v.size())
    fail("expected an integer, got " + quoted(s));
  if (x < min || x > max) {
    constexpr auto kLo = std::numeric_limits<std::int64_t>::min();
    constexpr auto kHi = std::numeric_limits<std::int64_t>::max();
    std::string want;
    if (min != kLo && max != kHi) {
      want = "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    } else if (min != kLo) {
      want = ">= " + std::to_string(min);
    } else {
      want = "<= " + std::to_string(max);
    }
    fail("must be " + want + ", got " + std::to_string(x));
  }
  return x;
}

std::uint64_t YamlNode::as_unsigned() const {
  const std::string& s = plain_scalar("a non-negative integer");
  const std::string_view v = strip_plus(s);
  std::uint64_t x = 0;
  if (!v.empty() && v[0] == '-') fail("expected a non-negative integer, got " + quoted(s));
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec == std::errc::result_out_of_range) fail("integer out of range: " + quoted(s));
  if (ec != std::errc() || end != v.data() + v.size()) {
    fail("expected a non-negative integer, got " + quoted(s));
  }
  return x;
}

bool YamlNode::as_bool() const {
  const std::string& s = plain_scalar("true or false");
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  fail("expected true or false, got " + quoted(s));
}

std::string YamlNode::as_string() const {
  if (!node_.IsScalar()) fail("expected a string, got " + describe(node_));
  return node_.Scalar();
}

std::size_t YamlNode::as_choice(std::span<const std::string_view> names) const {
  if (!node_.IsScalar()) fail("expected one of " + join(names, ", ") + "; got " + describe(node_));
  const std::string& s = node_.Scalar();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) return i;
  }
  fail("expected one of " + join(names, ", ") + "; got " + quoted(s));
}

void YamlNode::as_numbers(std::span<double> out, const Range& range) const {
  const std::string want = "expected " + std::to_string(out.size()) +
                           (out.size() == 1 ? " number" : " numbers") + ", got ";
  if (!node_.IsSequence()) fail(want + describe(node_));
  if (node_.size() != out.size()) fail(want + std::to_string(node_.size()));
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = (*this)[i].as_number(range);
}

std::vector<double> YamlNode::as_numbers(std::size_t count, const Range& range) const {
  std::vector<double> v(count);
  as_numbers(std::span<double>(v), range);
  return v;
}

Eigen::Vector3d YamlNode::as_vec3(const Range& range) const {
  Eigen::Vector3d v;
  as_numbers(std::span<double>(v.data(), 3), range);
  return v;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> YamlNode::as_min_max(const Range& range) const {
  const Eigen::Vector3d min = get("min").as_vec3(range);
  const Eigen::Vector3d max = get("max").as_vec3(range);
  for (int i = 0; i < 3; ++i) {
    if (!(max[i] > min[i])) {
      fail_member("max", std::string("must exceed min on every axis (") + "xyz"[i] + ": max " +
                             format_number(max[i]) + " <= min " + format_number(min[i]) + ")");
    }
  }
  return {min, max};
}

double YamlNode::number_or(std::string_view key, double fallback, const Range& range) const {
  const auto n = find(key);
  return n ? n->as_number(range) : fallback;
}

bool YamlNode::bool_or(std::string_view key, bool fallback) const {
  const auto n = find(key);
  return n ? n->as_bool() : fallback;
}

}  // namespace vigil::config
