#pragma once
// The little HTTP/1.1 the gateway's web view needs, as pure functions over byte buffers (no
// sockets, no heap): parse one request head, route it, format a response head. Everything else
// (keep-alive, bodies, chunking) is refused: each connection carries one GET or HEAD and is closed
// after the answer (Connection: close), which keeps a misbehaving browser cheap.
#include <cstddef>
#include <span>
#include <string_view>

namespace vigil::web {

enum class Method { kGet, kHead, kOther };

struct Request {
  enum class Status {
    kIncomplete,  // no end of head yet: read more (unless the buffer is full: kTooLarge)
    kOk,
    kBad,       // malformed: 400
    kTooLarge,  // head longer than the buffer: 431
    kVersion,   // not HTTP/1.0 or 1.1: 505
  };
  Status status = Status::kIncomplete;
  Method method = Method::kOther;
  std::string_view method_text;  // into the parsed buffer
  std::string_view path;         // target without query or fragment
  std::size_t head_bytes = 0;    // through the blank line
  const char* error = "";        // what was malformed (for the 400 body and the log)
};

// Parses the request head at the start of `in`. capacity: the most bytes the caller will ever
// hold for a head (in.size() == capacity without an end of head is kTooLarge). Accepts CRLF line
// ends (LF alone too, as RFC 9112 allows). A request with a body (Content-Length > 0 or any
// Transfer-Encoding) is kBad: nothing here takes one. O(in.size()).
Request parse_request(std::string_view in, std::size_t capacity);

enum class Route { kPage, kState, kHistory, kNotFound };
// "/" and "/index.html": the page; "/state.json"; "/history.json". O(path).
Route route(std::string_view path);

// "HTTP/1.1 <code> <reason>" with Content-Type, Content-Length, Cache-Control: no-store,
// Connection: close (and Allow: GET, HEAD for 405). Returns the length written, 0 when out is too
// small. O(1).
std::size_t format_head(int code, std::string_view content_type, std::size_t content_length,
                        std::span<char> out);
const char* reason_phrase(int code);

}  // namespace vigil::web
