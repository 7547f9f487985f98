// forage.Config: a validated experiment config as Python sees it, and
// forage.load_config(). A Config owns its LoadedConfig (shared, immutable
// once loaded); its field views keep it alive.
#ifndef FORAGE_PYTHON_CONFIG_OBJECT_H_
#define FORAGE_PYTHON_CONFIG_OBJECT_H_

#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "forage/proto/config_loader.h"
#include "forage/proto/forage.pb.h"

namespace forage::python {

// A read-only view of one message of a config: attribute access reads its
// fields by their text-proto names, with every default filled in (the
// profile's included). Sub-messages are views; repeated fields are lists;
// enums are their names ("MPFA").
struct MessageView {
  std::shared_ptr<const void> owner;  // keeps `message` alive
  const google::protobuf::Message* message = nullptr;
  std::string path;  // dotted path from the config, "" for the config itself
};

struct Config : MessageView {
  std::shared_ptr<const proto::LoadedConfig> loaded;
  std::string source;  // the file name, or "<text>"
};

// Registers Config, MessageView, ConfigError and load_config in `m`.
void RegisterConfig(pybind11::module_& m);

// Raises forage.ConfigError with every problem of `errors` (at least one).
[[noreturn]] void RaiseConfigError(const std::vector<proto::ConfigError>& errors);

// The config behind a Python forage.Config; raises TypeError for anything else.
const Config& ConfigOf(const pybind11::handle& object);

}  // namespace forage::python

#endif  // FORAGE_PYTHON_CONFIG_OBJECT_H_
