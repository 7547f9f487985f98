#include "python/config_object.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/text_format.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "forage/common/cli.h"
#include "forage/proto/json_document.h"
#include "forage/sim_core/genes.h"

namespace py = pybind11;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

namespace forage::python {

namespace {

// forage.ConfigError, created once by RegisterConfig and kept for the life of
// the process (the interpreter owns the module that holds it too).
PyObject* g_config_error = nullptr;

}  // namespace

void RaiseConfigError(const std::vector<proto::ConfigError>& errors) {
  py::list items;
  for (const proto::ConfigError& e : errors) {
    py::dict item;
    item["file"] = e.file;
    item["line"] = e.line;
    item["column"] = e.column;
    item["field"] = e.field;
    item["message"] = e.message;
    items.append(item);
  }
  std::string text;
  for (const proto::ConfigError& e : errors) {
    // A problem that is not in a file (a genome given from Python) starts
    // with its field.
    const std::string line = e.ToString();
    text += (text.empty() ? "" : "\n") + (e.file.empty() ? line.substr(2) : line);
  }
  py::object error = py::reinterpret_borrow<py::object>(g_config_error)(text);
  error.attr("errors") = items;
  PyErr_SetObject(g_config_error, error.ptr());
  throw py::error_already_set();
}

namespace {

py::object FieldValue(const std::shared_ptr<const void>& owner, const Message& message,
                      const FieldDescriptor* field, int index, const std::string& path);

py::object SingularValue(const std::shared_ptr<const void>& owner, const Message& message,
                         const FieldDescriptor* field, const std::string& path) {
  const Reflection* r = message.GetReflection();
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      return py::int_(r->GetInt32(message, field));
    case FieldDescriptor::CPPTYPE_INT64:
      return py::int_(r->GetInt64(message, field));
    case FieldDescriptor::CPPTYPE_UINT32:
      return py::int_(r->GetUInt32(message, field));
    case FieldDescriptor::CPPTYPE_UINT64:
      return py::int_(r->GetUInt64(message, field));
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return py::float_(r->GetDouble(message, field));
    case FieldDescriptor::CPPTYPE_FLOAT:
      return py::float_(r->GetFloat(message, field));
    case FieldDescriptor::CPPTYPE_BOOL:
      return py::bool_(r->GetBool(message, field));
    case FieldDescriptor::CPPTYPE_ENUM:
      return py::str(r->GetEnum(message, field)->name());
    case FieldDescriptor::CPPTYPE_STRING:
      return py::str(r->GetString(message, field));
    case FieldDescriptor::CPPTYPE_MESSAGE:
      return py::cast(MessageView{owner, &r->GetMessage(message, field), path});
  }
  return py::none();
}

py::object FieldValue(const std::shared_ptr<const void>& owner, const Message& message,
                      const FieldDescriptor* field, int index, const std::string& path) {
  if (index < 0) return SingularValue(owner, message, field, path);
  const Reflection* r = message.GetReflection();
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      return py::int_(r->GetRepeatedInt32(message, field, index));
    case FieldDescriptor::CPPTYPE_INT64:
      return py::int_(r->GetRepeatedInt64(message, field, index));
    case FieldDescriptor::CPPTYPE_UINT32:
      return py::int_(r->GetRepeatedUInt32(message, field, index));
    case FieldDescriptor::CPPTYPE_UINT64:
      return py::int_(r->GetRepeatedUInt64(message, field, index));
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return py::float_(r->GetRepeatedDouble(message, field, index));
    case FieldDescriptor::CPPTYPE_FLOAT:
      return py::float_(r->GetRepeatedFloat(message, field, index));
    case FieldDescriptor::CPPTYPE_BOOL:
      return py::bool_(r->GetRepeatedBool(message, field, index));
    case FieldDescriptor::CPPTYPE_ENUM:
      return py::str(r->GetRepeatedEnum(message, field, index)->name());
    case FieldDescriptor::CPPTYPE_STRING:
      return py::str(r->GetRepeatedString(message, field, index));
    case FieldDescriptor::CPPTYPE_MESSAGE:
      return py::cast(MessageView{owner, &r->GetRepeatedMessage(message, field, index),
                                  path + "[" + std::to_string(index) + "]"});
  }
  return py::none();
}

std::vector<std::string> FieldNames(const Message& message) {
  std::vector<std::string> names;
  const google::protobuf::Descriptor* d = message.GetDescriptor();
  for (int i = 0; i < d->field_count(); ++i) names.push_back(d->field(i)->name());
  return names;
}

py::object GetField(const MessageView& view, const std::string& name) {
  const FieldDescriptor* field = view.message->GetDescriptor()->FindFieldByName(name);
  const std::string path = view.path.empty() ? name : view.path + "." + name;
  if (field == nullptr) {
    const std::string near = cli::ClosestMatch(name, FieldNames(*view.message));
    const std::string where = view.path.empty() ? "the config" : "'" + view.path + "'";
    throw py::attribute_error(where + " has no field '" + name + "'" +
                              (near.empty() ? "" : " (did you mean '" + near + "'?)"));
  }
  if (!field->is_repeated()) return FieldValue(view.owner, *view.message, field, -1, path);
  py::list items;
  const int n = view.message->GetReflection()->FieldSize(*view.message, field);
  for (int i = 0; i < n; ++i) items.append(FieldValue(view.owner, *view.message, field, i, path));
  return items;
}

py::dict ToDict(const MessageView& view) {
  py::dict out;
  for (const std::string& name : FieldNames(*view.message)) {
    py::object value = GetField(view, name);
    if (py::isinstance<MessageView>(value)) value = ToDict(value.cast<const MessageView&>());
    if (py::isinstance<py::list>(value)) {
      py::list items;
      for (py::handle item : value) {
        items.append(py::isinstance<MessageView>(item) ? ToDict(item.cast<const MessageView&>())
                                                       : py::reinterpret_borrow<py::object>(item));
      }
      value = items;
    }
    out[py::str(name)] = value;
  }
  return out;
}

std::string ViewText(const MessageView& view) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(*view.message, &text);
  return text;
}

// One --set override, "FIELD=VALUE", from a Python value: numbers in the
// shortest form that reads back as the same double, booleans as the text
// format spells them, strings as they are (enum names, quoted strings or
// message text).
std::string OverrideText(const std::string& field, const py::handle& value) {
  if (py::isinstance<py::bool_>(value))
    return field + "=" + (value.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::int_>(value)) return field + "=" + py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value)) {
    const double v = value.cast<double>();
    if (!std::isfinite(v)) {
      throw py::value_error("set: field '" + field + "': must be a finite number (got " +
                            py::repr(value).cast<std::string>() + ")");
    }
    return field + "=" + py::repr(value).cast<std::string>();
  }
  if (py::isinstance<py::str>(value)) return field + "=" + value.cast<std::string>();
  throw py::type_error("set: field '" + field +
                       "': a value must be a bool, int, float or str (got " +
                       py::str(value.get_type().attr("__name__")).cast<std::string>() + ")");
}

std::vector<std::string> Overrides(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (auto item : set.cast<py::dict>()) {
      out.push_back(OverrideText(py::str(item.first).cast<std::string>(), item.second));
    }
    return out;
  }
  for (py::handle item : set) {
    if (!py::isinstance<py::str>(item)) {
      throw py::type_error("set: give a dict {field: value} or strings \"FIELD=VALUE\"");
    }
    out.push_back(item.cast<std::string>());
  }
  return out;
}

// A str names a file when one exists there, or when it has none of the
// characters a config's text needs (':' or '{'); otherwise it is the text.
bool IsPath(const py::object& source, std::string* as_text) {
  if (py::isinstance(source, py::module_::import("os").attr("PathLike"))) {
    *as_text = py::str(py::module_::import("os").attr("fspath")(source)).cast<std::string>();
    return true;
  }
  if (!py::isinstance<py::str>(source)) {
    throw py::type_error("load_config: give a path (str or os.PathLike) or a config's text");
  }
  *as_text = source.cast<std::string>();
  std::error_code ec;
  if (std::filesystem::is_regular_file(*as_text, ec)) return true;
  return as_text->find_first_of(":{\n") == std::string::npos;
}

Config LoadConfig(const py::object& source, const py::object& set) {
  const std::vector<std::string> overrides = Overrides(set);
  std::string given;
  const bool is_path = IsPath(source, &given);
  auto loaded = std::make_shared<proto::LoadedConfig>();
  std::vector<proto::ConfigError> errors;
  const bool ok =
      is_path ? proto::LoadExperimentFile(given, overrides, loaded.get(), &errors)
              : proto::LoadExperimentText(given, "<text>", overrides, loaded.get(), &errors);
  if (!ok) RaiseConfigError(errors);
  // The views read the config with every default filled in, so that a field
  // reads as the value the simulator uses.
  auto filled = std::make_shared<pb::ExperimentConfig>(proto::WithDefaultsFilled(loaded->proto));
  if (loaded->proto.has_genome()) *filled->mutable_genome() = loaded->proto.genome();
  Config config;
  config.message = filled.get();
  config.owner = std::shared_ptr<const void>(filled);
  config.loaded = loaded;
  config.source = is_path ? given : "<text>";
  return config;
}

py::dict GeneBounds(const Config& config) {
  py::dict out;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    out[py::str(sim::kGenes[i].name)] =
        py::make_tuple(config.loaded->bounds.lower[i], config.loaded->bounds.upper[i]);
  }
  return out;
}

}  // namespace

const Config& ConfigOf(const py::handle& object) {
  if (!py::isinstance<Config>(object)) {
    throw py::type_error("expected a forage.Config (from forage.load_config), got " +
                         py::str(object.get_type().attr("__name__")).cast<std::string>());
  }
  return object.cast<const Config&>();
}

void RegisterConfig(py::module_& m) {
  g_config_error = PyErr_NewExceptionWithDoc(
      "forage.ConfigError",
      "A config, override or genome that does not validate. str() is every problem, one per "
      "line, as the command-line tools print them; .errors is a list of dicts with file, line, "
      "column, field and message.",
      PyExc_ValueError, nullptr);
  m.add_object("ConfigError", py::handle(g_config_error));

  py::class_<MessageView>(m, "ConfigMessage",
                          "A read-only view of one message of a config; its fields are "
                          "attributes named as in the text proto.")
      .def("__getattr__", &GetField, py::arg("name"))
      .def("__dir__", [](const MessageView& v) { return FieldNames(*v.message); })
      .def("to_dict", &ToDict, "The message's fields as a dict (sub-messages as dicts).")
      .def_property_readonly(
          "path", [](const MessageView& v) { return v.path; },
          "The dotted path of this message from the config.")
      .def("__repr__", [](const MessageView& v) {
        return "<forage.ConfigMessage " + v.path + " {" + ViewText(v) + "}>";
      });

  py::class_<Config, MessageView>(m, "Config",
                                  "A validated experiment config (forage.load_config). Every "
                                  "field of the text proto is an attribute, with its default "
                                  "filled in: config.robots, config.model.robot_radius, "
                                  "config.ga.population, config.algorithm == 'MPFA'.")
      .def_property_readonly(
          "text", [](const Config& c) { return c.loaded->text; },
          "The config as text: the file's, or with the overrides applied, the text proto "
          "a run store would keep.")
      .def_property_readonly(
          "source", [](const Config& c) { return c.source; },
          "The file it was read from, or '<text>'.")
      .def_property_readonly("gene_bounds", &GeneBounds,
                             "The GA's bounds of each gene, {name: (lower, upper)}, in the "
                             "config's units (docs/ga.md).")
      .def("__repr__", [](const Config& c) {
        return "<forage.Config " + c.source + ": " + c.loaded->proto.name() + " " +
               pb::Algorithm_Name(c.loaded->proto.algorithm()) + ", " +
               std::to_string(c.loaded->trial.robots) + " robots>";
      });

  m.def("load_config", &LoadConfig, py::arg("path_or_text"), py::arg("set") = py::none(),
        "Reads and validates an experiment config exactly as the command-line tools do.\n\n"
        "path_or_text: a file path (str or os.PathLike), or the config's text proto.\n"
        "set: overrides applied after parsing, as --set does: a dict {\"robots\": 32, "
        "\"ga.population\": 20, \"model.profile\": \"CPFA_ARGOS\"} or a list of "
        "\"FIELD=VALUE\" strings.\n"
        "Raises forage.ConfigError (a ValueError) naming the file, line and field of every "
        "problem, with the command-line tools' texts.");
}

}  // namespace forage::python
