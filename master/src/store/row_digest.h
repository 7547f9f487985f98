// A BLAKE2b-256 digest (libsodium) over a row's fields, for the run store's
// integrity check. Each field is added with its type and length, so that no
// two different rows give the same byte stream.
#ifndef FORAGE_MASTER_SRC_ROW_DIGEST_H_
#define FORAGE_MASTER_SRC_ROW_DIGEST_H_

#include <sodium.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace forage::master {

class RowDigest {
 public:
  // `domain` names what is digested (and its layout version).
  explicit RowDigest(const std::string& domain) {
    crypto_generichash_init(&state_, nullptr, 0, kBytes);
    Add(domain);
  }
  RowDigest& Add(int64_t v) {
    Tagged('i', &v, sizeof v);
    return *this;
  }
  RowDigest& Add(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    Tagged('d', &bits, sizeof bits);
    return *this;
  }
  RowDigest& Add(const std::string& bytes) {
    const uint64_t n = bytes.size();
    Tagged('s', &n, sizeof n);
    crypto_generichash_update(&state_, reinterpret_cast<const unsigned char*>(bytes.data()),
                              bytes.size());
    return *this;
  }
  // 64 lowercase hex digits. Call once.
  std::string Hex() {
    unsigned char out[kBytes];
    crypto_generichash_final(&state_, out, kBytes);
    char hex[2 * kBytes + 1];
    sodium_bin2hex(hex, sizeof hex, out, kBytes);
    return hex;
  }

 private:
  static constexpr size_t kBytes = 32;
  // Little-endian hosts only (x86-64, arm64), like the rest of the store.
  void Tagged(char tag, const void* p, size_t n) {
    crypto_generichash_update(&state_, reinterpret_cast<const unsigned char*>(&tag), 1);
    crypto_generichash_update(&state_, static_cast<const unsigned char*>(p), n);
  }
  crypto_generichash_state state_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_SRC_ROW_DIGEST_H_
