// Sockets with deadlines (net.h).
#include "remote/net.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace volio::render::remote {

namespace {

Error net_error(std::string msg) { return make_error(Errc::cannot_open, "", std::nullopt, std::move(msg)); }

int ms_until(Clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return left <= 0 ? 0 : left > 1000000 ? 1000000 : static_cast<int>(left);
}

bool wait_for(int fd, short events, Clock::time_point deadline) {
    for (;;) {
        pollfd p{fd, events, 0};
        const int r = ::poll(&p, 1, ms_until(deadline));
        if (r > 0) return true;
        if (r == 0) return false;
        if (errno != EINTR) return true;  // the next call reports it
    }
}

std::string endpoint_text(const Endpoint& e) {
    return (e.host.find(':') != std::string::npos ? "[" + e.host + "]" : e.host) + ":" + std::to_string(e.port);
}

}  // namespace

Clock::time_point deadline_in(double seconds) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

Socket::~Socket() { close(); }
Socket& Socket::operator=(Socket&& o) noexcept {
    if (this != &o) {
        close();
        fd_ = o.fd_;
        o.fd_ = -1;
    }
    return *this;
}
void Socket::close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

Result<Endpoint> parse_endpoint(const std::string& text, const std::string& what) {
    auto bad = [&](const std::string& why) {
        return make_error(Errc::usage, "", std::nullopt, what + " " + text.substr(0, 200) + ": " + why);
    };
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0) return bad("wants HOST:PORT");
    Endpoint e;
    e.host = text.substr(0, colon);
    if (e.host.size() >= 2 && e.host.front() == '[' && e.host.back() == ']') e.host = e.host.substr(1, e.host.size() - 2);
    const std::string port = text.substr(colon + 1);
    if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
        return bad("the port is not a number");
    const unsigned long p = std::stoul(port);
    if (p > 65535) return bad("the port is not in 0..65535");
    e.port = static_cast<std::uint16_t>(p);
    return e;
}

bool is_loopback(const std::string& host) {
    if (host == "localhost" || host == "::1") return true;
    in_addr a{};
    return ::inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

Result<Socket> connect_to(const Endpoint& e, double timeout_s) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(e.port);
    if (int rc = ::getaddrinfo(e.host.c_str(), port.c_str(), &hints, &res); rc != 0)
        return net_error(endpoint_text(e) + ": cannot resolve the host: " + ::gai_strerror(rc));
    std::string why = "no address";
    const auto deadline = deadline_in(timeout_s);
    for (addrinfo* a = res; a; a = a->ai_next) {
        Socket s(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol));
        if (!s.open()) {
            why = std::strerror(errno);
            continue;
        }
        int rc = ::connect(s.fd(), a->ai_addr, a->ai_addrlen);
        if (rc != 0 && errno == EINPROGRESS) {
            if (!wait_for(s.fd(), POLLOUT, deadline)) {
                why = "timed out";
                continue;
            }
            int err = 0;
            socklen_t len = sizeof err;
            ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &err, &len);
            rc = err ? -1 : 0;
            errno = err;
        }
        if (rc != 0) {
            why = std::strerror(errno);
            continue;
        }
        const int one = 1;
        ::setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        ::freeaddrinfo(res);
        return s;
    }
    ::freeaddrinfo(res);
    return net_error(endpoint_text(e) + ": cannot connect: " + why);
}

Result<Socket> listen_on(const Endpoint& e, std::uint16_t& bound_port) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* res = nullptr;
    const std::string port = std::to_string(e.port);
    if (int rc = ::getaddrinfo(e.host.c_str(), port.c_str(), &hints, &res); rc != 0)
        return net_error(endpoint_text(e) + ": cannot resolve the address: " + ::gai_strerror(rc));
    std::string why = "no address";
    for (addrinfo* a = res; a; a = a->ai_next) {
        Socket s(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol));
        if (!s.open()) {
            why = std::strerror(errno);
            continue;
        }
        const int one = 1;
        ::setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (::bind(s.fd(), a->ai_addr, a->ai_addrlen) != 0 || ::listen(s.fd(), 8) != 0) {
            why = std::strerror(errno);
            continue;
        }
        sockaddr_storage ss{};
        socklen_t len = sizeof ss;
        ::getsockname(s.fd(), reinterpret_cast<sockaddr*>(&ss), &len);
        bound_port = ntohs(ss.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&ss)->sin6_port
                                                    : reinterpret_cast<sockaddr_in*>(&ss)->sin_port);
        ::freeaddrinfo(res);
        return s;
    }
    ::freeaddrinfo(res);
    return net_error(endpoint_text(e) + ": cannot listen: " + why);
}

Socket accept_from(const Socket& listener) {
    const int fd = ::accept4(listener.fd(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return Socket();
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return Socket(fd);
}

bool readable(const Socket& s, int timeout_ms) {
    pollfd p{s.fd(), POLLIN, 0};
    return ::poll(&p, 1, timeout_ms) > 0;
}

Status send_all(const Socket& s, std::span<const std::byte> b, Clock::time_point deadline) {
    std::size_t done = 0;
    while (done < b.size()) {
        const ssize_t n = ::send(s.fd(), b.data() + done, b.size() - done, MSG_NOSIGNAL);
        if (n > 0) {
            done += static_cast<std::size_t>(n);
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (!wait_for(s.fd(), POLLOUT, deadline)) return net_error("timed out sending (the peer does not read)");
            continue;
        }
        return net_error(std::string("cannot send: ") + std::strerror(errno));
    }
    return Status::success();
}

Status recv_all(const Socket& s, std::span<std::byte> b, Clock::time_point deadline, const std::string& what) {
    std::size_t done = 0;
    while (done < b.size()) {
        const ssize_t n = ::recv(s.fd(), b.data() + done, b.size() - done, 0);
        if (n > 0) {
            done += static_cast<std::size_t>(n);
            continue;
        }
        if (n == 0)
            return net_error("the connection closed " + std::string(done ? "in the middle of " : "before ") + what);
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) {
            if (!wait_for(s.fd(), POLLIN, deadline))
                return make_error(Errc::cannot_open, "", std::nullopt, "timed out waiting for " + what);
            continue;
        }
        return net_error("cannot receive " + what + ": " + std::strerror(errno));
    }
    return Status::success();
}

Status send_message(const Socket& s, Msg type, std::span<const std::byte> payload, Clock::time_point deadline) {
    const auto h = make_header(type, static_cast<std::uint32_t>(payload.size()));
    if (Status st = send_all(s, h, deadline); !st) return st;
    return send_all(s, payload, deadline);
}

}  // namespace volio::render::remote
