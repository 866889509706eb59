// actseq's errors as Python exceptions: one class per actseq::Error kind, each carrying the command line's exit code
// (`exit_code`) and its one-line message, so a script can tell bad input from a bug as the shell does.
#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <new>
#include <string>

#include "actseq/core/error.hpp"
#include "actseq/core/message.hpp"
#include "bindings.hpp"

namespace actseq::python {

namespace {

struct ErrorClass {
  const char* name;
  int exit_code;
  const char* doc;
};

// Exit codes as actseq::Error's subclasses give them (README's table); index 0 is the root.
constexpr std::array<ErrorClass, 8> kErrorClasses = {{
    {"Error", 1, "Root of actseq's errors (exit code 1 on its own: a check failed)."},
    {"ConfigError", 2, "Bad usage, option or parameter value (exit code 2)."},
    {"InputError", 3, "Malformed input file or value: bad CSV/XML/JSON, damaged shard (exit code 3)."},
    {"MissingIdError", 4, "A reference to an id that does not exist (exit code 4)."},
    {"GeometryError", 5, "Degenerate or inconsistent geometry (exit code 5)."},
    {"IoError", 6, "File system failure: cannot read or write; the reason is in the message (exit code 6)."},
    {"ExternalError", 7, "An external engine failed: SUMO, LibTorch (exit code 7)."},
    {"InternalError", 10, "A broken invariant: a bug in actseq, please report it (exit code 10)."},
}};

// The classes, created once at import and kept for the interpreter's life (pybind11's own exceptions live so too).
std::array<PyObject*, kErrorClasses.size()> error_objects{};

PyObject* class_for_exit_code(int exit_code) {
  for (std::size_t i = 0; i < kErrorClasses.size(); ++i)
    if (kErrorClasses[i].exit_code == exit_code) return error_objects[i];
  return error_objects[0];
}

void set_python_error(int exit_code, const std::string& what) {
  PyObject* type = class_for_exit_code(exit_code);
  // The message as the command line prints it after "actseq: error: " (control bytes escaped, one line).
  const py::str message(one_line(what));
  const py::object instance = py::reinterpret_borrow<py::object>(type)(message);
  instance.attr("exit_code") = exit_code;
  PyErr_SetObject(type, instance.ptr());
}

}  // namespace

void register_errors(py::module_& module) {
  for (std::size_t i = 0; i < kErrorClasses.size(); ++i) {
    const ErrorClass& spec = kErrorClasses[i];
    // Bad parameters and bad input are also ValueErrors, file-system failures OSErrors: code that catches the
    // built-in kinds keeps working.
    py::object bases;
    if (i == 0)
      bases = py::reinterpret_borrow<py::object>(PyExc_Exception);
    else if (spec.exit_code == 2 || spec.exit_code == 3)
      bases = py::make_tuple(py::handle(error_objects[0]), py::handle(PyExc_ValueError));
    else if (spec.exit_code == 6)
      bases = py::make_tuple(py::handle(error_objects[0]), py::handle(PyExc_OSError));
    else
      bases = py::reinterpret_borrow<py::object>(error_objects[0]);
    py::dict attributes;
    attributes["exit_code"] = spec.exit_code;
    attributes["__doc__"] = spec.doc;
    const std::string qualified = fmt::format("actseq.{}", spec.name);
    error_objects[i] = PyErr_NewException(qualified.c_str(), bases.ptr(), attributes.ptr());
    if (error_objects[i] == nullptr) throw py::error_already_set();
    module.attr(spec.name) = py::handle(error_objects[i]);
  }

  // By value: pybind11's translator type is void(*)(std::exception_ptr).
  py::register_exception_translator([](std::exception_ptr thrown) {  // NOLINT(performance-unnecessary-value-param)
    if (!thrown) return;
    try {
      std::rethrow_exception(thrown);
    } catch (const Error& e) {
      set_python_error(e.exit_code(), e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      set_python_error(IoError("").exit_code(), e.what());
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (IndexError, ValueError, ...): its translator sets them
    } catch (const py::error_already_set&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw;  // MemoryError
    } catch (const std::exception& e) {
      set_python_error(InternalError("").exit_code(), e.what());  // as the command line: anything else is a bug
    }
  });
}

}  // namespace actseq::python
