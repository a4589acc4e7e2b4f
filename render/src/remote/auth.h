// Authentication by a shared token (spec/remote.md §3): the client proves it
// holds the token by HMAC-SHA256 over the server's fresh nonce; the token never
// crosses the wire. Internal header.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "remote/protocol.h"

namespace volio::render::remote {

// A fresh nonce from OpenSSL's generator.
Result<std::array<std::uint8_t, kNonceBytes>> make_nonce();
std::array<std::uint8_t, kMacBytes> auth_mac(const std::string& token, std::span<const std::uint8_t, kNonceBytes> nonce);
// Constant-time comparison of `mac` with the expected one (false for a wrong size).
bool mac_matches(const std::string& token, std::span<const std::uint8_t, kNonceBytes> nonce,
                 std::span<const std::uint8_t> mac);

}  // namespace volio::render::remote
