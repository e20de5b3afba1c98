#pragma once
// A small strict JSON reader for the web tests (RFC 8259 values; strings without \u escapes are
// enough for our output): parses what the gateway writes so the tests look at values, not text.
// Throws std::runtime_error naming the offset on malformed input.
#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vigil::test {

struct Json {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = Kind::kNull;
  bool b = false;
  double num = 0.0;
  std::string str;
  std::vector<Json> arr;
  std::map<std::string, Json> obj;

  bool is_null() const { return kind == Kind::kNull; }
  const Json& operator[](const std::string& k) const {
    const auto it = obj.find(k);
    if (kind != Kind::kObject || it == obj.end()) throw std::runtime_error("no key " + k);
    return it->second;
  }
  const Json& operator[](std::size_t i) const { return arr.at(i); }
  bool has(const std::string& k) const { return obj.count(k) != 0; }
};

class JsonReader {
 public:
  static Json parse(std::string_view text) {
    JsonReader r{text};
    Json v = r.value();
    r.ws();
    if (r.i_ != text.size()) r.fail("trailing characters");
    return v;
  }

 private:
  explicit JsonReader(std::string_view t) : t_(t) {}
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(std::string("JSON offset ") + std::to_string(i_) + ": " + what);
  }
  void ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\n' || t_[i_] == '\r' || t_[i_] == '\t'))
      ++i_;
  }
  bool eat(std::string_view w) {
    if (t_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }
  std::string string() {
    if (!eat("\"")) fail("expected string");
    std::string s;
    while (i_ < t_.size() && t_[i_] != '"') {
      if (static_cast<unsigned char>(t_[i_]) < 0x20) fail("control character in string");
      if (t_[i_] == '\\') {
        ++i_;
        if (i_ >= t_.size() || std::string_view("\"\\/bfnrt").find(t_[i_]) == std::string::npos)
          fail("bad escape");
      }
      s += t_[i_++];
    }
    if (!eat("\"")) fail("unterminated string");
    return s;
  }
  Json value() {
    ws();
    Json v;
    if (i_ >= t_.size()) fail("unexpected end");
    const char c = t_[i_];
    if (eat("null")) return v;
    if (eat("true") || eat("false")) {
      v.kind = Json::Kind::kBool;
      v.b = t_[i_ - 1] == 'e' && t_[i_ - 2] == 'u';
      return v;
    }
    if (c == '"') {
      v.kind = Json::Kind::kString;
      v.str = string();
      return v;
    }
    if (c == '[') {
      ++i_;
      v.kind = Json::Kind::kArray;
      ws();
      if (eat("]")) return v;
      for (;;) {
        v.arr.push_back(value());
        ws();
        if (eat("]")) return v;
        if (!eat(",")) fail("expected , or ]");
      }
    }
    if (c == '{') {
      ++i_;
      v.kind = Json::Kind::kObject;
      ws();
      if (eat("}")) return v;
      for (;;) {
        ws();
        std::string k = string();
        ws();
        if (!eat(":")) fail("expected :");
        if (v.obj.count(k)) fail("duplicate key");
        v.obj[k] = value();
        ws();
        if (eat("}")) return v;
        if (!eat(",")) fail("expected , or }");
      }
    }
    // Number: the JSON grammar, checked before strtod (which accepts more, e.g. "nan").
    const std::size_t start = i_;
    if (t_[i_] == '-') ++i_;
    if (i_ >= t_.size() || !std::isdigit(static_cast<unsigned char>(t_[i_]))) fail("bad value");
    while (i_ < t_.size() && (std::isdigit(static_cast<unsigned char>(t_[i_])) ||
                              std::string_view(".eE+-").find(t_[i_]) != std::string::npos))
      ++i_;
    const std::string n(t_.substr(start, i_ - start));
    char* end = nullptr;
    v.kind = Json::Kind::kNumber;
    v.num = std::strtod(n.c_str(), &end);
    if (end != n.c_str() + n.size()) fail("bad number");
    return v;
  }
  std::string_view t_;
  std::size_t i_ = 0;
};

}  // namespace vigil::test
