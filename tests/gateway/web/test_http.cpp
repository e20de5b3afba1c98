// The web view's HTTP parsing and response heads (gateway/web/http.hpp) on well-formed and
// malformed requests, written from RFC 9112's grammar rather than from the parser.
#include "gateway/web/http.hpp"

#include <gtest/gtest.h>

#include <string>

namespace vigil::web {
namespace {

using S = Request::Status;

Request parse(const std::string& s, std::size_t cap = 4096) {
  return parse_request(s, cap);
}

TEST(Http, SimpleGet) {
  const std::string in = "GET /state.json?x=1 HTTP/1.1\r\nHost: 127.0.0.1:8080\r\n\r\nextra";
  const Request r = parse(in);
  ASSERT_EQ(r.status, S::kOk) << r.error;
  EXPECT_EQ(r.method, Method::kGet);
  EXPECT_EQ(r.path, "/state.json");
  EXPECT_EQ(r.head_bytes, in.size() - 5);
  EXPECT_EQ(route(r.path), Route::kState);
}

TEST(Http, HeadAndBareLineFeeds) {
  const std::string in = "HEAD / HTTP/1.0\nUser-Agent: x\n\n";  // views point into it
  const Request r = parse(in);
  ASSERT_EQ(r.status, S::kOk) << r.error;
  EXPECT_EQ(r.method, Method::kHead);
  EXPECT_EQ(route(r.path), Route::kPage);
}

TEST(Http, OtherMethodsParseButAreNotGet) {
  const std::string in = "DELETE / HTTP/1.1\r\nHost: a\r\n\r\n";
  const Request r = parse(in);
  ASSERT_EQ(r.status, S::kOk);
  EXPECT_EQ(r.method, Method::kOther);
  EXPECT_EQ(r.method_text, "DELETE");
}

TEST(Http, IncompleteUntilTheBlankLine) {
  EXPECT_EQ(parse("").status, S::kIncomplete);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost: a\r\n").status, S::kIncomplete);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost: a\r\n\r").status, S::kIncomplete);
}

TEST(Http, TooLargeWhenTheBufferIsFullWithoutEnd) {
  const std::string in(64, 'a');
  EXPECT_EQ(parse(in, 64).status, S::kTooLarge);
  EXPECT_EQ(parse(in, 65).status, S::kIncomplete);
}

TEST(Http, MalformedRequestLines) {
  const char* bad[] = {
      "\r\n\r\n",                                    // empty request line
      " / HTTP/1.1\r\nHost: a\r\n\r\n",              // no method
      "GET\r\nHost: a\r\n\r\n",                      // no target
      "GET  HTTP/1.1\r\nHost: a\r\n\r\n",            // empty target
      "GET / HTTP/1.1 x\r\nHost: a\r\n\r\n",         // extra field
      "GET / HTTP/1\r\nHost: a\r\n\r\n",             // bad version
      "GET / FTP/1.1\r\nHost: a\r\n\r\n",            // not HTTP
      "GET state.json HTTP/1.1\r\nHost: a\r\n\r\n",  // target not origin-form
      "G(T / HTTP/1.1\r\nHost: a\r\n\r\n",           // bad method token
      "GET /\x7f HTTP/1.1\r\nHost: a\r\n\r\n",       // control character in target
  };
  for (const char* b : bad)
    EXPECT_EQ(parse(b).status, S::kBad) << b;
  constexpr char nul_inside[] = "GET /\0 HTTP/1.1\r\n\r\n";  // a NUL in the target
  EXPECT_EQ(parse(std::string(nul_inside, sizeof nul_inside - 1)).status, S::kBad);
  EXPECT_EQ(parse(std::string("GET /\0", 6)).status, S::kBad);  // NUL before the end
}

TEST(Http, MalformedHeaders) {
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost a\r\n\r\n").status, S::kBad);          // no colon
  EXPECT_EQ(parse("GET / HTTP/1.1\r\n: a\r\nHost: a\r\n\r\n").status, S::kBad);  // no name
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHo st: a\r\n\r\n").status, S::kBad);        // space in name
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost: a\r\n folded\r\n\r\n").status, S::kBad);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\n\r\n").status, S::kBad);  // 1.1 needs Host
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost: a\r\nContent-Length: 5\r\n\r\nhello").status, S::kBad);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n").status,
            S::kBad);
  EXPECT_EQ(parse("GET / HTTP/1.1\r\nhOsT: a\r\ncontent-length: 0\r\n\r\n").status, S::kOk);
}

TEST(Http, UnsupportedVersion) {
  EXPECT_EQ(parse("GET / HTTP/2.0\r\nHost: a\r\n\r\n").status, S::kVersion);
}

TEST(Http, Routes) {
  EXPECT_EQ(route("/"), Route::kPage);
  EXPECT_EQ(route("/index.html"), Route::kPage);
  EXPECT_EQ(route("/history.json"), Route::kHistory);
  EXPECT_EQ(route("/state.json/"), Route::kNotFound);
  EXPECT_EQ(route("/../etc/passwd"), Route::kNotFound);
}

TEST(Http, ResponseHead) {
  char buf[512];
  const std::size_t n = format_head(405, "text/plain", 12, buf);
  ASSERT_GT(n, 0u);
  const std::string h(buf, n);
  EXPECT_EQ(h.rfind("HTTP/1.1 405 Method Not Allowed\r\n", 0), 0u) << h;
  EXPECT_NE(h.find("\r\nContent-Length: 12\r\n"), std::string::npos);
  EXPECT_NE(h.find("\r\nAllow: GET, HEAD\r\n"), std::string::npos);
  EXPECT_NE(h.find("\r\nConnection: close\r\n"), std::string::npos);
  EXPECT_EQ(h.substr(h.size() - 4), "\r\n\r\n");
  // The head must parse as a status line of the same grammar: exactly one blank line, at the end.
  EXPECT_EQ(h.find("\r\n\r\n"), h.size() - 4);
  char tiny[16];
  EXPECT_EQ(format_head(200, "text/html", 1, tiny), 0u);
}

}  // namespace
}  // namespace vigil::web
