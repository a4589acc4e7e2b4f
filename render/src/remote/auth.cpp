// HMAC-SHA256 authentication (auth.h), through OpenSSL's libcrypto.
#include "remote/auth.h"

#include "volio/remote.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cstdio>
#include <vector>

namespace volio::render {

Result<std::string> read_token_file(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return make_error(Errc::cannot_open, path, std::nullopt, "cannot open the token file");
    std::string token;
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && token.size() < 65536) token.append(buf, n);
    std::fclose(f);
    if (token.size() >= 65536) return make_error(Errc::corrupt, path, std::nullopt, "a token file of 64 KiB or more");
    if (!token.empty() && token.back() == '\n') token.pop_back();
    if (!token.empty() && token.back() == '\r') token.pop_back();
    if (token.size() < 16)
        return make_error(Errc::corrupt, path, std::nullopt,
                          "a token of " + std::to_string(token.size()) + " bytes (at least 16)");
    return token;
}

}  // namespace volio::render

namespace volio::render::remote {

Result<std::array<std::uint8_t, kNonceBytes>> make_nonce() {
    std::array<std::uint8_t, kNonceBytes> n{};
    if (RAND_bytes(n.data(), static_cast<int>(n.size())) != 1)
        return make_error(Errc::internal, "", std::nullopt, "the random generator failed");
    return n;
}

std::array<std::uint8_t, kMacBytes> auth_mac(const std::string& token, std::span<const std::uint8_t, kNonceBytes> nonce) {
    std::vector<std::uint8_t> msg(kAuthContext.begin(), kAuthContext.end());
    msg.insert(msg.end(), nonce.begin(), nonce.end());
    std::array<std::uint8_t, kMacBytes> mac{};
    unsigned len = 0;
    HMAC(EVP_sha256(), token.data(), static_cast<int>(token.size()), msg.data(), msg.size(), mac.data(), &len);
    return mac;
}

bool mac_matches(const std::string& token, std::span<const std::uint8_t, kNonceBytes> nonce,
                 std::span<const std::uint8_t> mac) {
    if (mac.size() != kMacBytes) return false;
    const auto want = auth_mac(token, nonce);
    return CRYPTO_memcmp(want.data(), mac.data(), kMacBytes) == 0;
}

}  // namespace volio::render::remote
