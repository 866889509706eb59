// What the pybind11 module's parts share: their registration functions, numpy arrays that own a moved C++ vector
// (no copy), and JSON <-> Python conversion for the dict-shaped results and parameters.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace actseq::python {

namespace py = pybind11;

// One per source file: each adds its functions and classes to the module.
void register_errors(py::module_& module);
void register_map(py::module_& module);
void register_label(py::module_& module);
void register_dataset(py::module_& module);
void register_metrics(py::module_& module);

// A numpy array over `values`, which it takes over (moved, not copied) and frees with itself. `shape` must multiply
// to values.size().
template <typename T>
py::array_t<T> owning_array(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  const py::capsule release(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), owned->data(), release);
}
template <typename T>
py::array_t<T> owning_array(std::vector<T>&& values) {
  const auto size = static_cast<py::ssize_t>(values.size());
  return owning_array(std::move(values), {size});
}

// Marks an array read-only (views of an immutable C++ value: writing into them would change it behind its back).
inline py::array read_only(py::array array) {
  array.attr("setflags")(py::arg("write") = false);
  return array;
}

// JSON as Python (dict, list, str, int, float, bool, None) and back; ConfigError for a value JSON cannot hold.
py::object to_python(const nlohmann::json& value);
nlohmann::json to_json(py::handle value, const std::string& what);

// "c", "tl", "tr", "ll", "lr" codes of a label array's values (data::Action order).
std::string action_code(long value, const std::string& what);

}  // namespace actseq::python
