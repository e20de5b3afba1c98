#pragma once
// The gateway's live web view: a tiny HTTP/1.1 server on a non-blocking TCP socket, driven from
// the gateway's loop (no threads). poll() accepts, reads, answers and writes whatever the sockets
// take without blocking; a client that has not sent a complete request and read its whole answer
// within client_timeout is dropped, so a slow or stuck browser costs a slot, never the cycle.
//
//   GET /              the page (web_page.hpp: inline JS, 3D view and plots, nothing external)
//   GET /state.json    the current cycle (set_state(): the caller's JSON)
//   GET /history.json  distance, speed limit and state of the last `history` cycles
//
// Other paths 404, other methods 405, malformed heads 400, heads over max_request bytes 431,
// more than max_clients at once 503. One request per connection (Connection: close).
// Loopback only unless allow_remote: the view has no authentication.
//
// Memory: client slots, their buffers, the state and the history ring are sized in open(); poll(),
// set_state() and add_history() allocate nothing. Not thread-safe.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gateway/web/http.hpp"

namespace vigil::web {

struct WebOptions {
  std::size_t max_clients = 4;
  std::size_t max_request = 4096;      // bytes of a request head
  std::size_t max_state = 256 * 1024;  // bytes of /state.json
  std::size_t history = 3000;          // cycles in /history.json (30 s at 100 Hz)
  std::uint64_t client_timeout_ns = 2'000'000'000;
  bool allow_remote = false;  // bind a non-loopback address
};

struct WebCounters {
  std::uint64_t accepted = 0;
  std::uint64_t answered = 0;   // 200
  std::uint64_t refused = 0;    // 4xx/5xx answers
  std::uint64_t busy = 0;       // 503: no free slot
  std::uint64_t timed_out = 0;  // dropped by client_timeout
  std::uint64_t io_errors = 0;  // reset connections and the like
  std::uint64_t state_too_large = 0;
};

// One cycle of the history ring. distance_m NaN: none.
struct HistoryPoint {
  double t = 0.0;
  double distance_m = 0.0;
  double speed_limit = 0.0;
  const char* state = "";  // a static string (to_string(SafetyState))
};

class WebServer {
 public:
  // Binds "HOST:PORT" (port 0: ephemeral; see port()). nullptr and `error` naming the address and
  // the reason (parse, non-loopback without allow_remote, bind). Start-up.
  static std::unique_ptr<WebServer> open(std::string_view address, const WebOptions& options,
                                         std::string& error);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  std::uint16_t port() const { return port_; }
  // Accept, read, answer, write, drop timed-out clients. Never blocks. O(clients + bytes moved).
  void poll(std::uint64_t now_ns);
  // Waits up to timeout_ns for socket activity (then poll() has work). For the loop's idle time.
  void wait(std::uint64_t timeout_ns);
  // True when a client waits for /state.json: set_state() before the next poll() answers it.
  bool state_wanted() const;
  // The body of /state.json: the concatenation of parts (copied). Too long for max_state: the
  // previous state stays, counted in state_too_large. O(bytes).
  void set_state(std::span<const std::string_view> parts);
  // Appends a cycle to the history ring (oldest dropped). O(1).
  void add_history(const HistoryPoint& p);
  const WebCounters& counters() const { return counters_; }

 private:
  struct Client;
  WebServer(int fd, std::uint16_t port, const WebOptions& options);
  void accept_clients(std::uint64_t now_ns);
  void read_request(Client& c);
  void answer(Client& c);
  void answer_error(Client& c, int code, std::string_view why);
  void write_out(Client& c);
  void close_client(Client& c);
  std::size_t format_history(std::span<char> out) const;

  int fd_;
  std::uint16_t port_;
  WebOptions options_;
  std::vector<Client> clients_;
  std::vector<char> state_;
  std::size_t state_size_ = 0;
  bool have_state_ = false;
  std::vector<HistoryPoint> history_;
  std::size_t history_head_ = 0;
  std::size_t history_count_ = 0;
  WebCounters counters_;
};

}  // namespace vigil::web
