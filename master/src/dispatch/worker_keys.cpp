#include "forage/master/dispatch/worker_keys.h"

#include <sys/stat.h>

#include <filesystem>

#include "forage/proto/curve_keys.h"

namespace forage::master {

namespace {
std::string In(const std::string& dir, const char* name) {
  return (std::filesystem::path(dir) / name).string();
}
}  // namespace

bool WriteKeyDirectory(const std::string& dir, std::string* error) {
  std::error_code ec;
  const bool made = std::filesystem::create_directories(dir, ec);
  if (ec) {
    *error = "cannot create " + dir + ": " + ec.message();
    return false;
  }
  if (made) chmod(dir.c_str(), 0700);
  const std::string authorized = In(dir, "authorized_workers");
  for (const char* name : {"master.key", "master.key_secret", "worker.key", "worker.key_secret",
                           "authorized_workers"}) {
    if (std::filesystem::exists(In(dir, name))) {
      *error = In(dir, name) +
               " exists already: keys are never overwritten (remove them, or "
               "choose another directory)";
      return false;
    }
  }
  proto::CurveKeyPair master, worker;
  if (!proto::GenerateCurveKeyPair(&master, error) ||
      !proto::GenerateCurveKeyPair(&worker, error) ||
      !proto::WriteCurveKeyPair(dir, "master", master, error) ||
      !proto::WriteCurveKeyPair(dir, "worker", worker, error)) {
    return false;
  }
  return proto::WriteAuthorizedKeys(authorized, {worker.public_key}, error);
}

bool LoadServerKeys(const std::string& dir, CurveServer* out, std::string* error) {
  proto::CurveKeyPair master;
  if (!proto::ReadCurveCertificate(In(dir, "master.key_secret"), /*need_secret=*/true, &master,
                                   error) ||
      !proto::ReadAuthorizedKeys(In(dir, "authorized_workers"), &out->authorized, error)) {
    return false;
  }
  out->public_key = master.public_key;
  out->secret_key = master.secret_key;
  return true;
}

bool MakeRunKeys(const std::string& run_dir, CurveServer* out, std::string* keys_dir,
                 std::string* error) {
  *keys_dir = In(run_dir, "keys");
  // The run's keys stay for its later sessions: a worker started by hand
  // with --keys RUN_DIR/keys reads them once, and after a kill and a resume
  // it must still be the worker the master authorizes.
  if (std::filesystem::exists(In(*keys_dir, "worker.key_secret")) &&
      LoadServerKeys(*keys_dir, out, error)) {
    return true;
  }
  std::error_code ec;
  std::filesystem::remove_all(*keys_dir, ec);  // incomplete or unreadable: made anew
  if (ec) {
    *error = "cannot replace " + *keys_dir + ": " + ec.message();
    return false;
  }
  return WriteKeyDirectory(*keys_dir, error) && LoadServerKeys(*keys_dir, out, error);
}

}  // namespace forage::master
