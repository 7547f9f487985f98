// ZeroMQ peers for tests that talk to a real forage-master (as a DEALER, like
// a worker) or to a real forage-worker (as a ROUTER, like a master), plus a
// raw TCP client for bytes that are not ZeroMQ at all. Every wait has a
// generous timeout, only so that a broken peer fails the test instead of
// hanging it.
#ifndef FORAGE_TESTS_COMMON_ZMQ_UTIL_H_
#define FORAGE_TESTS_COMMON_ZMQ_UTIL_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <zmq.hpp>

#include "forage/proto/protocol.h"
#include "forage/proto/wire.pb.h"

namespace forage::testing {

// Parses a frame as an Envelope whatever its protocol_version; nullopt when
// the bytes are not an Envelope.
inline std::optional<pb::Envelope> ParseEnvelope(const std::string& bytes) {
  pb::Envelope e;
  if (!e.ParseFromString(bytes)) return std::nullopt;
  return e;
}

// A DEALER connected to `endpoint` (what a worker is to the master).
class Dealer {
 public:
  Dealer(zmq::context_t& ctx, const std::string& endpoint)
      : socket_(ctx, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }

  // Sends one frame of raw bytes.
  void SendBytes(const std::string& bytes) {
    socket_.send(zmq::buffer(bytes), zmq::send_flags::none);
  }
  // Sends `e` framed with this build's protocol version.
  void Send(pb::Envelope e) { SendBytes(proto::Frame(e)); }

  // The next message that is not a heartbeat; nullopt after `timeout` of
  // silence. A frame that is not an Envelope comes back as an empty Envelope.
  std::optional<pb::Envelope> Receive(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, left);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      zmq::message_t msg;
      if (!socket_.recv(msg, zmq::recv_flags::dontwait)) continue;
      std::optional<pb::Envelope> e = ParseEnvelope(msg.to_string());
      if (!e) return pb::Envelope();
      if (e->has_heartbeat()) continue;
      return e;
    }
  }

  // Keep unsent messages this long on close (default 0: drop them).
  void SetLinger(int ms) { socket_.set(zmq::sockopt::linger, ms); }
  zmq::socket_t& socket() { return socket_; }

 private:
  zmq::socket_t socket_;
};

// A ROUTER bound to a free port on 127.0.0.1 (what the master is to a worker).
class Router {
 public:
  explicit Router(zmq::context_t& ctx, const std::string& bind = "tcp://127.0.0.1:*")
      : socket_(ctx, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::router_mandatory, 1);
    socket_.bind(bind);
    endpoint_ = socket_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }

  struct Message {
    std::string identity;
    std::string bytes;  // the last part
    int parts = 0;      // after the identity
  };
  // The next two-part message (identity, payload); nullopt after `timeout`.
  std::optional<Message> Receive(std::chrono::milliseconds timeout) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, timeout);
    if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
    zmq::message_t identity;
    if (!socket_.recv(identity, zmq::recv_flags::dontwait)) return std::nullopt;
    Message m;
    m.identity = identity.to_string();
    for (bool more = identity.more(); more;) {
      zmq::message_t part;
      if (!socket_.recv(part, zmq::recv_flags::none)) break;
      more = part.more();
      m.bytes = part.to_string();
      ++m.parts;
    }
    return m;
  }
  void SendBytes(const std::string& identity, const std::string& bytes) {
    socket_.send(zmq::buffer(identity), zmq::send_flags::sndmore);
    socket_.send(zmq::buffer(bytes), zmq::send_flags::none);
  }
  void Send(const std::string& identity, pb::Envelope e) { SendBytes(identity, proto::Frame(e)); }
  // As Send, but a peer that has disconnected (ROUTER_MANDATORY's
  // EHOSTUNREACH) returns false instead of throwing: for messages such as
  // heartbeats that a peer may rightly have left before they go out.
  bool TrySend(const std::string& identity, pb::Envelope e) {
    try {
      Send(identity, std::move(e));
      return true;
    } catch (const zmq::error_t& error) {
      if (error.num() == EHOSTUNREACH) return false;
      throw;
    }
  }

 private:
  zmq::socket_t socket_;
  std::string endpoint_;
};

// Watches a socket's connection events (zmq_socket_monitor).
class SocketMonitor {
 public:
  SocketMonitor(zmq::context_t& ctx, zmq::socket_t& watched, const std::string& name)
      : watched_(watched.handle()), pair_(ctx, zmq::socket_type::pair) {
    const std::string address = "inproc://monitor-" + name;
    if (zmq_socket_monitor(watched_, address.c_str(), ZMQ_EVENT_ALL) != 0) {
      throw zmq::error_t();
    }
    pair_.set(zmq::sockopt::linger, 0);
    pair_.connect(address);
  }
  // Stops the monitor before its reading end closes (the watched socket must
  // outlive this object), so the watched socket never reports into a closed pipe.
  ~SocketMonitor() { zmq_socket_monitor(watched_, nullptr, 0); }
  SocketMonitor(const SocketMonitor&) = delete;
  SocketMonitor& operator=(const SocketMonitor&) = delete;
  // Waits for an event in `mask` (e.g. ZMQ_EVENT_DISCONNECTED); false after `timeout`.
  bool WaitFor(int mask, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      zmq::pollitem_t item{pair_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, left);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      zmq::message_t event, address;
      if (!pair_.recv(event, zmq::recv_flags::dontwait)) continue;
      if (event.more()) (void)pair_.recv(address, zmq::recv_flags::none);
      if (event.size() < 2) continue;
      uint16_t id = 0;
      std::memcpy(&id, event.data(), sizeof id);
      if (id & mask) return true;
    }
  }

 private:
  void* watched_;
  zmq::socket_t pair_;
};

// Connects a plain TCP socket to 127.0.0.1:port, writes `bytes`, then reads
// until the peer closes or `timeout` passes. True when the bytes were written.
inline bool RawTcpSend(int port, const std::string& bytes, std::chrono::milliseconds timeout) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  size_t sent = 0;
  while (ok && sent < bytes.size()) {
    const ssize_t n = send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      ok = false;
      break;
    }
    sent += static_cast<size_t>(n);
  }
  if (ok) {
    shutdown(fd, SHUT_WR);  // end of our bytes: the peer closes rather than waits
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(timeout.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((timeout.count() % 1000) * 1000);
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[512];
    while (recv(fd, buf, sizeof buf, 0) > 0) {
    }
  }
  close(fd);
  return ok;
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_COMMON_ZMQ_UTIL_H_
