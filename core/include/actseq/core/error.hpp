// The one exception hierarchy of actseq: every error names the file, line or id it is about.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace actseq {

// Root of all actseq errors; the CLI maps subclasses to exit codes and prints "actseq: <kind>: <what>". A plain
// Error is a check that failed (dataset check): exit 1.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  virtual int exit_code() const noexcept { return 1; }
  virtual const char* kind() const noexcept { return "error"; }
};

// Malformed input file or value (bad XML/JSON/CSV, NaN coordinate, wrong header...).
class InputError : public Error {
 public:
  InputError(const std::string& file, std::optional<long> line, const std::string& what);
  explicit InputError(const std::string& what) : Error(what) {}
  int exit_code() const noexcept override { return 3; }
};

// A reference to an id that does not exist (unknown lane, missing node).
class MissingIdError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 4; }
};

// Degenerate or inconsistent geometry.
class GeometryError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 5; }
};

// File system failure (cannot open, cannot write, rename failed).
class IoError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 6; }
};

// Invalid parameter value or command-line usage.
class ConfigError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 2; }
};

// Failure inside an external engine (SUMO, LibTorch).
class ExternalError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 7; }
};

// A broken invariant: a bug in actseq, not the user's input or a failed check (exit 10, "internal error").
class InternalError : public Error {
 public:
  using Error::Error;
  int exit_code() const noexcept override { return 10; }
  const char* kind() const noexcept override { return "internal error"; }
};

// "file:line: what" (line omitted when unknown).
std::string located(const std::string& file, std::optional<long> line, const std::string& what);

// Joins problems into one message: "N problems: a; b; c" (first `max_listed` shown).
std::string join_problems(const std::vector<std::string>& problems, std::size_t max_listed = 20);

}  // namespace actseq
