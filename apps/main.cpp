// The actseq command line: parse, validate, call a module, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>

#include "actseq/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"actseq: action-sequence labels and predictions for vehicles in urban traffic"};
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const actseq::Error& e) {
    std::cerr << "actseq: error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "actseq: internal error: " << e.what() << "\n";
    return 10;
  }
  return 0;
}
