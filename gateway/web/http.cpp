// HTTP/1.1 request parsing and response heads for the web view (see http.hpp).
#include "gateway/web/http.hpp"

#include <cstdio>

namespace vigil::web {
namespace {

bool is_tchar(char c) {
  if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
  return std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

Request bad(Request r, const char* why) {
  r.status = Request::Status::kBad;
  r.error = why;
  return r;
}

}  // namespace

Request parse_request(std::string_view in, std::size_t capacity) {
  Request r;
  // End of head: the first empty line.
  std::size_t end = std::string_view::npos;
  std::size_t body = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '\n') continue;
    if (i + 1 < in.size() && in[i + 1] == '\n') {
      end = i + 1;
      body = i + 2;
      break;
    }
    if (i + 2 < in.size() && in[i + 1] == '\r' && in[i + 2] == '\n') {
      end = i + 1;
      body = i + 3;
      break;
    }
  }
  if (end == std::string_view::npos) {
    // A request line is short; a NUL or a head without a line feed early on is not HTTP.
    if (in.find('\0') != std::string_view::npos) return bad(r, "NUL byte in request");
    r.status = in.size() >= capacity ? Request::Status::kTooLarge : Request::Status::kIncomplete;
    return r;
  }
  r.head_bytes = body;
  std::string_view head = in.substr(0, end);
  if (head.find('\0') != std::string_view::npos) return bad(r, "NUL byte in request");
  auto next_line = [&head]() {
    const std::size_t nl = head.find('\n');
    std::string_view line = head.substr(0, nl);
    head.remove_prefix(nl == std::string_view::npos ? head.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  };
  std::string_view line = next_line();
  // request-line = method SP request-target SP HTTP-version
  const std::size_t sp1 = line.find(' ');
  if (sp1 == 0 || sp1 == std::string_view::npos) return bad(r, "request line: no method");
  const std::size_t sp2 = line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || sp2 == sp1 + 1) return bad(r, "request line: no target");
  if (line.find(' ', sp2 + 1) != std::string_view::npos) return bad(r, "request line: extra space");
  r.method_text = line.substr(0, sp1);
  for (char c : r.method_text)
    if (!is_tchar(c)) return bad(r, "request line: bad method");
  std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (version.size() != 8 || version.substr(0, 5) != "HTTP/" || version[6] != '.' ||
      version[5] < '0' || version[5] > '9' || version[7] < '0' || version[7] > '9') {
    return bad(r, "request line: bad version");
  }
  if (target.front() != '/') return bad(r, "request line: target must start with /");
  for (char c : target) {
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7F)
      return bad(r, "request line: bad character in target");
  }
  const std::size_t q = target.find_first_of("?#");
  r.path = target.substr(0, q);
  if (r.method_text == "GET") {
    r.method = Method::kGet;
  } else if (r.method_text == "HEAD") {
    r.method = Method::kHead;
  }
  bool host = false;
  while (!head.empty()) {
    line = next_line();
    if (line.empty()) break;
    if (line.front() == ' ' || line.front() == '\t') return bad(r, "header: obsolete line folding");
    const std::size_t colon = line.find(':');
    if (colon == 0 || colon == std::string_view::npos) return bad(r, "header: no name");
    const std::string_view name = line.substr(0, colon);
    for (char c : name)
      if (!is_tchar(c)) return bad(r, "header: bad name");
    const std::string_view value = trim(line.substr(colon + 1));
    if (iequals(name, "host")) host = true;
    if (iequals(name, "transfer-encoding")) return bad(r, "request body not accepted");
    if (iequals(name, "content-length") && value != "0") return bad(r, "request body not accepted");
  }
  if (version == "HTTP/1.1" && !host) return bad(r, "HTTP/1.1 request without Host");
  if (version != "HTTP/1.1" && version != "HTTP/1.0") {
    r.status = Request::Status::kVersion;
    r.error = "HTTP version not supported";
    return r;
  }
  r.status = Request::Status::kOk;
  return r;
}

Route route(std::string_view path) {
  if (path == "/" || path == "/index.html") return Route::kPage;
  if (path == "/state.json") return Route::kState;
  if (path == "/history.json") return Route::kHistory;
  return Route::kNotFound;
}

const char* reason_phrase(int code) {
  switch (code) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Error";
  }
}

std::size_t format_head(int code, std::string_view content_type, std::size_t content_length,
                        std::span<char> out) {
  const int k = std::snprintf(
      out.data(), out.size(),
      "HTTP/1.1 %d %s\r\nContent-Type: %.*s\r\nContent-Length: %zu\r\n"
      "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n%sConnection: close\r\n\r\n",
      code, reason_phrase(code), static_cast<int>(content_type.size()), content_type.data(),
      content_length, code == 405 ? "Allow: GET, HEAD\r\n" : "");
  if (k < 0 || static_cast<std::size_t>(k) >= out.size()) return 0;
  return static_cast<std::size_t>(k);
}

}  // namespace vigil::web
