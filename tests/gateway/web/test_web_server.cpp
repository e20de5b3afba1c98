// The web view's server (gateway/web/web_server.hpp) over real loopback sockets, driven by poll()
// with a manual time: answers, malformed and oversized requests, a client that never reads, more
// clients than slots, and the loopback-only rule. No timed assertions: time is the test's.
#include "gateway/web/web_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <string>
#include <string_view>

#include "gateway/web/web_page.hpp"
#include "tests/gateway/web/mini_json.hpp"

namespace vigil::web {
namespace {

int connect_to(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  return fd;
}

void send_all(int fd, std::string_view s) {
  while (!s.empty()) {
    const ssize_t k = ::send(fd, s.data(), s.size(), MSG_NOSIGNAL);
    if (k <= 0) return;  // the server may have closed (oversized requests)
    s.remove_prefix(static_cast<std::size_t>(k));
  }
}

// Polls the server until the client's answer is complete (the server closes), bounded by rounds.
std::string exchange(WebServer& srv, int fd, std::uint64_t now = 1) {
  std::string out;
  for (int round = 0; round < 2000; ++round) {
    srv.poll(now);
    char buf[65536];
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5) <= 0) continue;
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k <= 0) break;
    out.append(buf, static_cast<std::size_t>(k));
  }
  ::close(fd);
  return out;
}

std::string request(WebServer& srv, std::string_view req) {
  const int fd = connect_to(srv.port());
  send_all(fd, req);
  return exchange(srv, fd);
}

int status_of(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::stoi(response.substr(9, 3));
}

std::string body_of(const std::string& response) {
  const std::size_t p = response.find("\r\n\r\n");
  return p == std::string::npos ? "" : response.substr(p + 4);
}

std::unique_ptr<WebServer> open_server(WebOptions o = {}) {
  std::string error;
  auto s = WebServer::open("127.0.0.1:0", o, error);
  EXPECT_TRUE(s) << error;
  return s;
}

TEST(WebServer, ServesThePageWithContentLength) {
  auto srv = open_server();
  const std::string r = request(*srv, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_EQ(status_of(r), 200) << r.substr(0, 200);
  EXPECT_EQ(body_of(r), page_html());
  EXPECT_NE(r.find("Content-Length: " + std::to_string(page_html().size()) + "\r\n"),
            std::string::npos);
  // Self-contained: the scene code is inlined, nothing is fetched from elsewhere.
  EXPECT_NE(page_html().find("var VigilScene"), std::string_view::npos);
  EXPECT_EQ(page_html().find("/*VIGIL_SCENE_JS*/"), std::string_view::npos);
  EXPECT_EQ(page_html().find("http://"), std::string_view::npos);
  EXPECT_EQ(page_html().find("https://"), std::string_view::npos);
  EXPECT_EQ(page_html().find("src="), std::string_view::npos);
  const std::string h = request(*srv, "HEAD / HTTP/1.0\r\n\r\n");
  EXPECT_EQ(status_of(h), 200);
  EXPECT_EQ(body_of(h), "");
}

TEST(WebServer, StateIsTheCallersLatestAndWaitsForIt) {
  auto srv = open_server();
  const int fd = connect_to(srv->port());
  send_all(fd, "GET /state.json HTTP/1.1\r\nHost: x\r\n\r\n");
  for (int i = 0; i < 200 && !srv->state_wanted(); ++i) {
    srv->poll(1);
    ::usleep(1000);
  }
  ASSERT_TRUE(srv->state_wanted());
  const std::string_view parts[] = {"{\"a\":", "1}"};
  srv->set_state(parts);
  const std::string r = exchange(*srv, fd);
  ASSERT_EQ(status_of(r), 200);
  EXPECT_EQ(body_of(r), "{\"a\":1}");
  EXPECT_FALSE(srv->state_wanted());
}

TEST(WebServer, HistoryIsValidJsonOldestDropped) {
  WebOptions o;
  o.history = 3;
  auto srv = open_server(o);
  const char* states[] = {"a", "b", "c", "d"};
  for (int i = 0; i < 4; ++i)
    srv->add_history({i * 0.01, i == 2 ? std::nan("") : 1.0 - i * 0.1, 0.5, states[i]});
  const std::string r = request(*srv, "GET /history.json HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_EQ(status_of(r), 200) << r;
  const auto j = vigil::test::JsonReader::parse(body_of(r));
  ASSERT_EQ(j["t"].arr.size(), 3u);
  EXPECT_DOUBLE_EQ(j["t"][0].num, 0.01);
  EXPECT_TRUE(j["distance_m"][1].is_null());
  EXPECT_EQ(j["state"][2].str, "d");
}

TEST(WebServer, RefusesWhatItDoesNotServe) {
  auto srv = open_server();
  EXPECT_EQ(status_of(request(*srv, "GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n")), 404);
  EXPECT_EQ(status_of(request(*srv, "POST / HTTP/1.1\r\nHost: x\r\n\r\n")), 405);
  EXPECT_NE(request(*srv, "PUT / HTTP/1.1\r\nHost: x\r\n\r\n").find("Allow: GET, HEAD"),
            std::string::npos);
  EXPECT_EQ(status_of(request(*srv, "GARBAGE\r\n\r\n")), 400);
  EXPECT_EQ(status_of(request(*srv, "GET / HTTP/1.1\r\n\r\n")), 400);  // no Host
  EXPECT_EQ(status_of(request(*srv, "GET / HTTP/3.0\r\nHost: x\r\n\r\n")), 505);
  EXPECT_EQ(status_of(request(*srv, std::string("\x16\x03\x01\x02\0\x01\0\0", 8))), 400);  // TLS
  EXPECT_GE(srv->counters().refused, 7u);
}

TEST(WebServer, OversizedRequestIsCutOff) {
  WebOptions o;
  o.max_request = 256;
  auto srv = open_server(o);
  std::string big = "GET / HTTP/1.1\r\nHost: x\r\nX-Pad: " + std::string(100000, 'a') + "\r\n\r\n";
  const int fd = connect_to(srv->port());
  // Send what the socket takes without blocking; the server answers after 256 bytes.
  ::send(fd, big.data(), 4096, MSG_NOSIGNAL);
  const std::string r = exchange(*srv, fd);
  EXPECT_EQ(status_of(r), 431) << r;
}

TEST(WebServer, StuckClientsAreDroppedOthersServed) {
  WebOptions o;
  o.max_clients = 2;
  o.client_timeout_ns = 1000;
  auto srv = open_server(o);
  // Two clients that never send a complete request take both slots.
  const int a = connect_to(srv->port());
  const int b = connect_to(srv->port());
  send_all(a, "GET / HT");
  for (int i = 0; i < 50; ++i)
    srv->poll(10);
  // A third one finds no slot: 503 at once, the server does not wait for anybody.
  const int c = connect_to(srv->port());
  const std::string busy = exchange(*srv, c, 10);
  EXPECT_EQ(status_of(busy), 503) << busy;
  EXPECT_EQ(srv->counters().busy, 1u);
  // Past their deadline they are dropped and the slots serve again.
  srv->poll(5000);
  EXPECT_EQ(srv->counters().timed_out, 2u);
  const int d = connect_to(srv->port());
  send_all(d, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(status_of(exchange(*srv, d, 5000)), 200);
  ::close(a);
  ::close(b);
}

TEST(WebServer, AClientThatDoesNotReadCannotStallTheServer) {
  WebOptions o;
  o.client_timeout_ns = 1000;
  auto srv = open_server(o);
  const int slow = connect_to(srv->port());
  int small = 4096;
  ::setsockopt(slow, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  // Many pages requested, none read: the server's sends would block; poll() must return.
  send_all(slow, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  for (int i = 0; i < 100; ++i)
    srv->poll(10);
  const std::string ok = request(*srv, "GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(status_of(ok), 404);
  srv->poll(100000);
  EXPECT_GE(srv->counters().timed_out + srv->counters().answered, 1u);
  ::close(slow);
}

TEST(WebServer, LoopbackOnlyUnlessAllowed) {
  std::string error;
  EXPECT_FALSE(WebServer::open("0.0.0.0:0", {}, error));
  EXPECT_NE(error.find("not a loopback address"), std::string::npos) << error;
  EXPECT_FALSE(WebServer::open("192.168.1.5:8080", {}, error));
  EXPECT_FALSE(WebServer::open("127.0.0.1", {}, error));
  EXPECT_NE(error.find("--web '127.0.0.1'"), std::string::npos) << error;
  EXPECT_FALSE(WebServer::open("localhost:99999", {}, error));
  WebOptions remote;
  remote.allow_remote = true;
  EXPECT_TRUE(WebServer::open("0.0.0.0:0", remote, error)) << error;
  EXPECT_TRUE(WebServer::open("localhost:0", {}, error)) << error;
}

}  // namespace
}  // namespace vigil::web
