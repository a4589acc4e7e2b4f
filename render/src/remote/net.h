// TCP for the remote renderer: a socket that owns its descriptor, every send
// and receive bounded by a deadline (poll), and messages as protocol.h frames
// them. Errors are values (cannot_open for the network, corrupt for bytes that
// break the protocol). Internal header.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "remote/protocol.h"

namespace volio::render::remote {

using Clock = std::chrono::steady_clock;
Clock::time_point deadline_in(double seconds);

class Socket {
public:
    Socket() = default;
    explicit Socket(int fd) : fd_(fd) {}
    ~Socket();
    Socket(Socket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
    Socket& operator=(Socket&& o) noexcept;
    int fd() const { return fd_; }
    bool open() const { return fd_ >= 0; }
    void close();

private:
    int fd_ = -1;
};

struct Endpoint {
    std::string host;
    std::uint16_t port = 0;
};
// "HOST:PORT" ("[v6]:PORT" too); `what` names the flag in messages.
Result<Endpoint> parse_endpoint(const std::string& text, const std::string& what);
bool is_loopback(const std::string& host);  // 127.0.0.0/8, ::1, localhost

Result<Socket> connect_to(const Endpoint& e, double timeout_s);
// A listening socket; `bound_port` receives the port (the one chosen for port 0).
Result<Socket> listen_on(const Endpoint& e, std::uint16_t& bound_port);
// An accepted connection, or an empty socket when none is waiting.
Socket accept_from(const Socket& listener);
// Whether `s` has bytes (or its end) to read within `timeout_ms`.
bool readable(const Socket& s, int timeout_ms);

Status send_all(const Socket& s, std::span<const std::byte> b, Clock::time_point deadline);
// Exactly b.size() bytes; the peer closing first is an error naming `what`.
Status recv_all(const Socket& s, std::span<std::byte> b, Clock::time_point deadline, const std::string& what);

Status send_message(const Socket& s, Msg type, std::span<const std::byte> payload, Clock::time_point deadline);

struct Message {
    Header header;
    std::vector<std::byte> payload;
};
// One message: the header by `header_deadline`, the payload by `deadline_s`
// after the header's first byte. A payload longer than `max_length(type)` is
// refused before it is read (limit_exceeded).
template <class MaxLength>
Result<Message> recv_message(const Socket& s, Clock::time_point header_deadline, double message_s,
                             MaxLength&& max_length) {
    std::array<std::byte, kHeaderBytes> hb{};
    if (Status st = recv_all(s, std::span(hb).first(1), header_deadline, "a message"); !st) return st.error();
    const auto deadline = deadline_in(message_s);
    if (Status st = recv_all(s, std::span(hb).subspan(1), deadline, "a message header"); !st) return st.error();
    auto h = parse_header(hb);
    if (!h) return h.take_error();
    const std::uint64_t max = max_length(h->type);
    if (h->length > max)
        return make_error(Errc::limit_exceeded, "", std::nullopt,
                          std::string(msg_name(h->type)) + " of " + std::to_string(h->length) + " bytes (at most " +
                              std::to_string(max) + ")");
    Message m;
    m.header = *h;
    m.payload.resize(h->length);
    if (Status st = recv_all(s, m.payload, deadline, msg_name(h->type)); !st) return st.error();
    return m;
}

}  // namespace volio::render::remote
