// The Python module `actseq`: the labeler, lane graphs, datasets with their rasters, and the metrics of
// `actseq eval`, over the same library functions as the command line (no LibTorch).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/data/action.hpp"
#include "bindings.hpp"

namespace actseq::python {

py::object to_python(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(value.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(value.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(value.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(value.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(value.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : value) list.append(to_python(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, item] : value.items()) dict[py::str(key)] = to_python(item);
      return dict;
    }
    default:
      throw InternalError("a JSON value of an unexpected type");
  }
}

nlohmann::json to_json(py::handle value, const std::string& what) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) return value.cast<std::int64_t>();
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) throw ConfigError(fmt::format("{}: keys must be strings", what));
      const auto name = key.cast<std::string>();
      object[name] = to_json(item, fmt::format("{}.{}", what, name));
    }
    return object;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json array = nlohmann::json::array();
    for (const auto& item : value) array.push_back(to_json(item, what));
    return array;
  }
  // numpy scalars (np.int64, np.bool_) are not Python ints: take their value.
  if (py::hasattr(value, "item") && py::hasattr(value, "ndim") && value.attr("ndim").cast<int>() == 0)
    return to_json(value.attr("item")(), what);
  throw ConfigError(fmt::format("{}: a {} is not a JSON value (dict, list, str, number, bool or None)", what,
                                py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

std::string action_code(long value, const std::string& what) {
  if (value < 0 || value >= static_cast<long>(data::action_count))
    throw ConfigError(fmt::format("{}: action {} is not one of 0..4 (c, tl, tr, ll, lr)", what, value));
  return std::string(data::to_code(data::all_actions[static_cast<std::size_t>(value)]));
}

}  // namespace actseq::python

PYBIND11_MODULE(actseq, module) {
  namespace py = pybind11;
  module.doc() =
      "actseq: action-sequence labels and predictions for vehicles in urban traffic, from Python.\n"
      "\n"
      "The same library functions as the `actseq` command line, with numpy arrays in and out:\n"
      "  read_map(path)               lane graph: summary, lane ids, centerlines, turns, successors, neighbours\n"
      "  label(map, tracks)           per-step actions (c, tl, tr, ll, lr), lanes, confidence, why not labelable\n"
      "  Dataset(path, split, raster) samples of a dataset folder: raster [frames, layers, H, W] float32, the 30\n"
      "                               future labels, SUMO truth where the dataset has it, metadata (DataLoader-ready)\n"
      "  average_precision, mean_ap, class_ap, ece, top_n_accuracy, evaluate, most_likely_sequences\n"
      "                               the metrics of `actseq eval` on numpy arrays\n"
      "  read_predictions, write_predictions   the predictions file `actseq eval --predictions` scores\n"
      "\n"
      "Actions are integers in the network's class order, ACTIONS = ('c', 'tl', 'tr', 'll', 'lr'); NO_ACTION\n"
      "(-1) where a step has none: test for it before indexing ACTIONS (ACTIONS[-1] is 'lr'). Errors are actseq.Error "
      "subclasses with the command line's message and `exit_code`.";
  module.attr("ACTIONS") = py::make_tuple("c", "tl", "tr", "ll", "lr");
  module.attr("NO_ACTION") = -1;
  module.attr("__version__") = "0.1.0";
  actseq::python::register_errors(module);
  actseq::python::register_map(module);
  actseq::python::register_label(module);
  actseq::python::register_dataset(module);
  actseq::python::register_metrics(module);
}
