// CURVE key pairs for authenticating workers and encrypting the master–worker
// link, in ZeroMQ's certificate format (the ZPL files of czmq's zcert):
//
//   NAME.key         the public key:   curve / public-key = "<40 Z85 chars>"
//   NAME.key_secret  both keys (0600): curve / public-key, secret-key
//
// `forage-master keygen DIR` writes master.key[_secret], worker.key[_secret]
// and DIR/authorized_workers (one Z85 public key per line, # comments), the
// workers the master admits.
#ifndef FORAGE_PROTO_CURVE_KEYS_H_
#define FORAGE_PROTO_CURVE_KEYS_H_

#include <set>
#include <string>

namespace forage::proto {

struct CurveKeyPair {
  std::string public_key;  // 40 Z85 characters
  std::string secret_key;  // 40 Z85 characters; empty when only the public key is known
};

// A fresh key pair (libzmq's zmq_curve_keypair). False when libzmq has no CURVE.
[[nodiscard]] bool GenerateCurveKeyPair(CurveKeyPair* out, std::string* error);

// Writes DIR/NAME.key and DIR/NAME.key_secret (mode 0600); refuses to
// overwrite either.
[[nodiscard]] bool WriteCurveKeyPair(const std::string& dir, const std::string& name,
                                     const CurveKeyPair& pair, std::string* error);

// Reads a certificate file: the public key, and the secret one when
// `need_secret`. Errors name the file and what is wrong.
[[nodiscard]] bool ReadCurveCertificate(const std::string& path, bool need_secret,
                                        CurveKeyPair* out, std::string* error);

// Reads an authorized-keys file: one Z85 public key per line; blank lines
// and lines starting with # (a whole-line comment: '#' is also a Z85 digit)
// are skipped. Errors name the file and line.
[[nodiscard]] bool ReadAuthorizedKeys(const std::string& path, std::set<std::string>* keys,
                                      std::string* error);

// Writes a new authorized-keys file listing `keys`; refuses to overwrite one.
[[nodiscard]] bool WriteAuthorizedKeys(const std::string& path, const std::set<std::string>& keys,
                                       std::string* error);

// Whether `key` is a well-formed Z85 CURVE key (40 characters that decode).
bool IsCurveKey(const std::string& key);

}  // namespace forage::proto

#endif  // FORAGE_PROTO_CURVE_KEYS_H_
