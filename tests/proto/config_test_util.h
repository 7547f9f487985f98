// Helpers shared by the proto tests.
#ifndef FORAGE_TESTS_PROTO_CONFIG_TEST_UTIL_H_
#define FORAGE_TESTS_PROTO_CONFIG_TEST_UTIL_H_

#include <catch2/catch.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "forage/proto/config_loader.h"

namespace forage::proto::testing {

// The errors of loading `text` as an experiment config named "test.textproto".
inline std::vector<ConfigError> ExperimentErrors(std::string_view text) {
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  const bool ok = LoadExperimentText(text, "test.textproto", &loaded, &errors);
  CHECK(ok == errors.empty());  // a load fails exactly when it reports errors
  return errors;
}

// The first error about `field`, or null.
inline const ConfigError* FindError(const std::vector<ConfigError>& errors,
                                    const std::string& field) {
  for (const ConfigError& e : errors) {
    if (e.field == field) return &e;
  }
  return nullptr;
}

}  // namespace forage::proto::testing

#endif  // FORAGE_TESTS_PROTO_CONFIG_TEST_UTIL_H_
