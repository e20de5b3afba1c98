// Non-blocking HTTP/1.1 server of the gateway's web view (see web_server.hpp).
#include "gateway/web/web_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "gateway/web/web_page.hpp"
#include "hal/udp/endpoint.hpp"

namespace vigil::web {

struct WebServer::Client {
  enum class Phase { kFree, kReading, kWaitingState, kWriting };
  int fd = -1;
  Phase phase = Phase::kFree;
  std::uint64_t deadline_ns = 0;
  bool state_ready = false;  // set_state() ran since it started waiting
  bool head_only = false;
  std::vector<char> in;
  std::size_t in_size = 0;
  std::vector<char> out;  // head (and body, but for the page)
  std::size_t out_size = 0;
  std::size_t out_pos = 0;
  std::string_view tail;  // the page: static, written after out
  std::size_t tail_pos = 0;
};

namespace {

constexpr std::size_t kHistoryBytesPerPoint = 64;

bool loopback(const hal::UdpEndpoint& e) {
  return e.address[0] == 127;
}

}  // namespace

std::unique_ptr<WebServer> WebServer::open(std::string_view address, const WebOptions& options,
                                           std::string& error) {
  const auto ep = hal::parse_endpoint(address, "--web", hal::PortRule::kLocal, error);
  if (!ep) return nullptr;
  if (!loopback(*ep) && !options.allow_remote) {
    error = "--web '" + std::string(address) +
            "': not a loopback address (the view has no authentication; --web-allow-remote "
            "to serve other hosts)";
    return nullptr;
  }
  if (options.max_clients == 0 || options.max_clients > 64 || options.max_request < 64 ||
      options.max_state == 0 || options.history == 0) {
    error = "--web: max_clients 1..64, history and max_state > 0, max_request >= 64";
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = "--web '" + std::string(address) + "': socket: " + std::strerror(errno);
    return nullptr;
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  std::memcpy(&sa.sin_addr.s_addr, ep->address.data(), 4);
  sa.sin_port = htons(ep->port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0 || ::listen(fd, 16) != 0) {
    error = "--web '" + std::string(address) + "': bind: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  socklen_t len = sizeof sa;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  return std::unique_ptr<WebServer>(new WebServer(fd, ntohs(sa.sin_port), options));
}

WebServer::WebServer(int fd, std::uint16_t port, const WebOptions& options)
    : fd_(fd), port_(port), options_(options) {
  clients_.resize(options.max_clients);
  const std::size_t body =
      std::max(options.max_state, options.history * kHistoryBytesPerPoint + 64) + 512;
  for (Client& c : clients_) {
    c.in.resize(options.max_request);
    c.out.resize(body);
  }
  state_.resize(options.max_state);
  history_.resize(options.history);
}

WebServer::~WebServer() {
  for (Client& c : clients_)
    close_client(c);
  ::close(fd_);
}

bool WebServer::state_wanted() const {
  for (const Client& c : clients_)
    if (c.phase == Client::Phase::kWaitingState) return true;
  return false;
}

void WebServer::set_state(std::span<const std::string_view> parts) {
  std::size_t n = 0;
  for (std::string_view p : parts)
    n += p.size();
  if (n > state_.size()) {
    ++counters_.state_too_large;
    return;
  }
  n = 0;
  for (std::string_view p : parts) {
    std::memcpy(state_.data() + n, p.data(), p.size());
    n += p.size();
  }
  state_size_ = n;
  have_state_ = true;
  // Every waiting client gets this state at the next poll().
  for (Client& c : clients_) {
    if (c.phase == Client::Phase::kWaitingState) c.state_ready = true;
  }
}

void WebServer::add_history(const HistoryPoint& p) {
  history_[history_head_] = p;
  history_head_ = (history_head_ + 1) % history_.size();
  if (history_count_ < history_.size()) ++history_count_;
}

std::size_t WebServer::format_history(std::span<char> out) const {
  std::size_t n = 0;
  auto put = [&](const char* fmt, auto... a) {
    if (n >= out.size()) return;
    const int k = std::snprintf(out.data() + n, out.size() - n, fmt, a...);
    n = k < 0 ? out.size() : n + static_cast<std::size_t>(k);
  };
  put("{\"t\":[");
  const std::size_t first = (history_head_ + history_.size() - history_count_) % history_.size();
  const char* keys[] = {"t", "distance_m", "speed_limit", "state"};
  for (int f = 0; f < 4; ++f) {
    if (f) put("],\"%s\":[", keys[f]);
    for (std::size_t i = 0; i < history_count_; ++i) {
      const HistoryPoint& p = history_[(first + i) % history_.size()];
      const char* sep = i ? "," : "";
      if (f == 0) put("%s%.3f", sep, p.t);
      if (f == 1) {
        if (std::isfinite(p.distance_m)) {
          put("%s%.4f", sep, p.distance_m);
        } else {
          put("%snull", sep);
        }
      }
      if (f == 2) put("%s%.3f", sep, p.speed_limit);
      if (f == 3) put("%s\"%s\"", sep, p.state);
    }
  }
  put("]}");
  return n >= out.size() ? 0 : n;
}

void WebServer::close_client(Client& c) {
  if (c.fd >= 0) ::close(c.fd);
  c.fd = -1;
  c.phase = Client::Phase::kFree;
}

void WebServer::accept_clients(std::uint64_t now_ns) {
  for (int k = 0; k < 16; ++k) {
    const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // EAGAIN: none waiting (other errors: try at the next poll)
    ++counters_.accepted;
    Client* slot = nullptr;
    for (Client& c : clients_) {
      if (c.phase == Client::Phase::kFree) {
        slot = &c;
        break;
      }
    }
    if (slot == nullptr) {
      // No slot: a best-effort 503 that the kernel's send buffer takes at once, then close.
      ++counters_.busy;
      char head[256];
      const char body[] = "busy: too many clients\n";
      const std::size_t n = format_head(503, "text/plain", sizeof body - 1, head);
      (void)::send(fd, head, n, MSG_NOSIGNAL | MSG_DONTWAIT);
      (void)::send(fd, body, sizeof body - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    slot->fd = fd;
    slot->phase = Client::Phase::kReading;
    slot->deadline_ns = now_ns + options_.client_timeout_ns;
    slot->in_size = 0;
    slot->out_size = slot->out_pos = 0;
    slot->tail = {};
    slot->tail_pos = 0;
  }
}

void WebServer::answer_error(Client& c, int code, std::string_view why) {
  ++counters_.refused;
  char body[256];
  const int k = std::snprintf(body, sizeof body, "%d %s: %.*s\n", code, reason_phrase(code),
                              static_cast<int>(why.size()), why.data());
  const std::size_t blen = k < 0 ? 0 : std::min(static_cast<std::size_t>(k), sizeof body - 1);
  c.out_size = format_head(code, "text/plain; charset=utf-8", blen, c.out);
  if (!c.head_only) {
    std::memcpy(c.out.data() + c.out_size, body, blen);
    c.out_size += blen;
  }
  c.out_pos = 0;
  c.phase = Client::Phase::kWriting;
}

void WebServer::read_request(Client& c) {
  while (c.in_size < c.in.size()) {
    const ssize_t k = ::recv(c.fd, c.in.data() + c.in_size, c.in.size() - c.in_size, 0);
    if (k > 0) {
      c.in_size += static_cast<std::size_t>(k);
      continue;
    }
    if (k == 0) {  // closed before a complete request
      close_client(c);
      return;
    }
    if (errno == EAGAIN || errno == EWOULDBLOCK) break;
    if (errno == EINTR) continue;
    ++counters_.io_errors;
    close_client(c);
    return;
  }
  const Request r = parse_request(std::string_view(c.in.data(), c.in_size), c.in.size());
  c.head_only = r.method == Method::kHead;
  switch (r.status) {
    case Request::Status::kIncomplete:
      return;
    case Request::Status::kTooLarge:
      answer_error(c, 431, "request head too large");  // cut off: the rest is not read
      return;
    case Request::Status::kBad:
      answer_error(c, 400, r.error);
      return;
    case Request::Status::kVersion:
      answer_error(c, 505, r.error);
      return;
    case Request::Status::kOk:
      break;
  }
  if (r.method == Method::kOther) {
    answer_error(c, 405, "only GET and HEAD");
    return;
  }
  switch (route(r.path)) {
    case Route::kNotFound:
      answer_error(c, 404, "try / or /state.json or /history.json");
      return;
    case Route::kPage: {
      const std::string_view page = page_html();
      c.out_size = format_head(200, "text/html; charset=utf-8", page.size(), c.out);
      c.tail = c.head_only ? std::string_view{} : page;
      c.phase = Client::Phase::kWriting;
      ++counters_.answered;
      return;
    }
    case Route::kHistory: {
      char head[512];
      const std::size_t body_room = c.out.size() - sizeof head;
      const std::size_t n = format_history(std::span<char>(c.out.data() + sizeof head, body_room));
      if (n == 0) {
        answer_error(c, 503, "history does not fit");
        return;
      }
      const std::size_t h = format_head(200, "application/json", n, head);
      // Head in front of the body (the body was formatted at offset sizeof head).
      std::memmove(c.out.data() + sizeof head - h, head, h);
      std::memmove(c.out.data(), c.out.data() + sizeof head - h, h + (c.head_only ? 0 : n));
      c.out_size = h + (c.head_only ? 0 : n);
      c.phase = Client::Phase::kWriting;
      ++counters_.answered;
      return;
    }
    case Route::kState:
      c.phase = Client::Phase::kWaitingState;
      c.state_ready = false;  // answered with a state set after the request
      return;
  }
}

void WebServer::answer(Client& c) {
  c.out_size = format_head(200, "application/json", state_size_, c.out);
  if (!c.head_only) {
    std::memcpy(c.out.data() + c.out_size, state_.data(), state_size_);
    c.out_size += state_size_;
  }
  c.out_pos = 0;
  c.phase = Client::Phase::kWriting;
  ++counters_.answered;
}

void WebServer::write_out(Client& c) {
  while (c.out_pos < c.out_size || c.tail_pos < c.tail.size()) {
    const bool head = c.out_pos < c.out_size;
    const char* p = head ? c.out.data() + c.out_pos : c.tail.data() + c.tail_pos;
    const std::size_t n = head ? c.out_size - c.out_pos : c.tail.size() - c.tail_pos;
    const ssize_t k = ::send(c.fd, p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k > 0) {
      (head ? c.out_pos : c.tail_pos) += static_cast<std::size_t>(k);
      continue;
    }
    if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (k < 0 && errno == EINTR) continue;
    ++counters_.io_errors;
    close_client(c);
    return;
  }
  // All sent: half-close so the browser sees the end, then free the slot.
  ::shutdown(c.fd, SHUT_WR);
  close_client(c);
}

void WebServer::poll(std::uint64_t now_ns) {
  accept_clients(now_ns);
  for (Client& c : clients_) {
    if (c.phase == Client::Phase::kFree) continue;
    if (now_ns >= c.deadline_ns) {
      ++counters_.timed_out;
      close_client(c);
      continue;
    }
    if (c.phase == Client::Phase::kReading) read_request(c);
    if (c.phase == Client::Phase::kWaitingState && c.state_ready && have_state_) answer(c);
    if (c.phase == Client::Phase::kWriting) write_out(c);
  }
}

void WebServer::wait(std::uint64_t timeout_ns) {
  // Fixed array: max_clients is small; slots beyond it are not polled (they cannot exist).
  pollfd fds[65];
  nfds_t n = 0;
  fds[n++] = {fd_, POLLIN, 0};
  for (const Client& c : clients_) {
    if (n == 65) break;
    if (c.phase == Client::Phase::kReading) fds[n++] = {c.fd, POLLIN, 0};
    if (c.phase == Client::Phase::kWriting) fds[n++] = {c.fd, POLLOUT, 0};
  }
  const auto ms = static_cast<int>(std::min<std::uint64_t>(timeout_ns / 1'000'000, 1000));
  ::poll(fds, n, ms);
}

}  // namespace vigil::web
