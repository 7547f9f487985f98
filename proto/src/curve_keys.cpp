#include "forage/proto/curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "forage/common/read_file.h"
#include "forage/common/utc_time.h"

namespace forage::proto {

namespace {

constexpr size_t kZ85KeyLength = 40;

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Writes `text` to a new file `path` with `mode`; refuses an existing one.
bool WriteNew(const std::string& path, const std::string& text, mode_t mode, std::string* error) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) {
    *error = errno == EEXIST ? path +
                                   " exists already: keys are never overwritten (remove it, "
                                   "or write the new keys elsewhere)"
                             : "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  // The mode given to open() is subject to the umask; the secret must be 0600.
  const bool ok = fchmod(fd, mode) == 0 &&
                  write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  fsync(fd) == 0;
  const int e = errno;
  close(fd);
  if (!ok) {
    *error = "cannot write " + path + ": " + std::strerror(e);
    return false;
  }
  return true;
}

std::string Certificate(const CurveKeyPair& pair, bool secret) {
  std::string text = "#   ****  Generated on " + NowUtc() + " by forage-master keygen  ****\n";
  if (secret) {
    text +=
        "#   ZeroMQ CURVE **Secret** Certificate\n"
        "#   DO NOT PROVIDE THIS FILE TO OTHER USERS nor change its permissions.\n";
  } else {
    text +=
        "#   ZeroMQ CURVE Public Certificate\n"
        "#   Exchange securely, or use a secure mechanism to verify the contents\n"
        "#   of this file after exchange. Store public certificates in your home\n"
        "#   directory, in the .curve subdirectory.\n";
  }
  text += "\nmetadata\ncurve\n    public-key = \"" + pair.public_key + "\"\n";
  if (secret) text += "    secret-key = \"" + pair.secret_key + "\"\n";
  return text;
}

bool ReadKeyFile(const std::string& path, std::string* text, std::string* error) {
  std::string why;
  if (ReadInputFile(path, text, &why, size_t{1} << 20)) return true;
  *error = path + ": " + why;
  return false;
}

}  // namespace

bool IsCurveKey(const std::string& key) {
  if (key.size() != kZ85KeyLength) return false;
  uint8_t bytes[32];
  return zmq_z85_decode(bytes, key.c_str()) != nullptr;
}

bool GenerateCurveKeyPair(CurveKeyPair* out, std::string* error) {
  char public_key[kZ85KeyLength + 1], secret_key[kZ85KeyLength + 1];
  if (zmq_curve_keypair(public_key, secret_key) != 0) {
    *error = std::string("cannot make a CURVE key pair: ") + zmq_strerror(zmq_errno()) +
             " (libzmq built without CURVE?)";
    return false;
  }
  out->public_key = public_key;
  out->secret_key = secret_key;
  return true;
}

bool WriteCurveKeyPair(const std::string& dir, const std::string& name, const CurveKeyPair& pair,
                       std::string* error) {
  const std::string stem = (std::filesystem::path(dir) / name).string();
  // Both checked first, so that a refusal leaves no half-written pair.
  for (const std::string& path : {stem + ".key", stem + ".key_secret"}) {
    if (std::filesystem::exists(path)) {
      *error = path +
               " exists already: keys are never overwritten (remove it, or write the new "
               "keys elsewhere)";
      return false;
    }
  }
  return WriteNew(stem + ".key_secret", Certificate(pair, true), 0600, error) &&
         WriteNew(stem + ".key", Certificate(pair, false), 0644, error);
}

bool ReadCurveCertificate(const std::string& path, bool need_secret, CurveKeyPair* out,
                          std::string* error) {
  std::string text;
  if (!ReadKeyFile(path, &text, error)) return false;
  *out = CurveKeyPair{};
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const std::string l = Trim(line);
    for (const auto& [name, slot] :
         {std::pair<const char*, std::string*>{"public-key", &out->public_key},
          {"secret-key", &out->secret_key}}) {
      if (l.rfind(name, 0) != 0) continue;
      const size_t q1 = l.find('"'), q2 = l.rfind('"');
      if (q1 == std::string::npos || q2 <= q1) continue;
      *slot = l.substr(q1 + 1, q2 - q1 - 1);
    }
  }
  if (!IsCurveKey(out->public_key)) {
    *error = path + ": no valid public-key = \"...\" (40 Z85 characters): not a CURVE certificate";
    return false;
  }
  if (need_secret && !IsCurveKey(out->secret_key)) {
    *error = path + ": no valid secret-key = \"...\": use the NAME.key_secret file, not NAME.key";
    return false;
  }
  // Checked once the file is known to hold a secret key: a public NAME.key
  // given by mistake is told so, not to chmod a file that holds no secret.
  if (need_secret) {
    struct stat st {};
    if (stat(path.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
      *error =
          path + " holds a secret key but others may read it (mode " + mode + "): chmod 600 it";
      return false;
    }
  }
  return true;
}

bool WriteAuthorizedKeys(const std::string& path, const std::set<std::string>& keys,
                         std::string* error) {
  std::string text =
      "# Worker public keys this master admits, one per line (from each worker's .key file).\n";
  for (const std::string& key : keys) text += key + "\n";
  return WriteNew(path, text, 0644, error);
}

bool ReadAuthorizedKeys(const std::string& path, std::set<std::string>* keys, std::string* error) {
  std::string text;
  if (!ReadKeyFile(path, &text, error)) return false;
  keys->clear();
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    // A comment is a whole line: '#' is a Z85 digit, so it may occur in a key.
    const std::string l = Trim(line);
    if (l.empty() || l[0] == '#') continue;
    if (!IsCurveKey(l)) {
      *error = path + ":" + std::to_string(number) +
               ": not a Z85 CURVE public key (40 characters, as in a worker's .key file)";
      return false;
    }
    keys->insert(l);
  }
  if (keys->empty()) {
    *error = path + " lists no worker key: no worker could join";
    return false;
  }
  return true;
}

}  // namespace forage::proto
