// The recording-noise options of the commands that simulate datasets (dataset build --sumo, sim export-argoverse).
#pragma once

#include <CLI/CLI.hpp>

#include "actseq/sim/noise.hpp"

namespace actseq::cli {

// --noise, --bias, --drop, --no-driver-behaviour, writing into `noise` (which must outlive the parse).
inline void add_noise_options(CLI::App& command, sim::NoiseParams& noise) {
  command.add_option("--noise", noise.position_sigma_m, "Recording noise: white position sigma per axis, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  command.add_option("--bias", noise.bias_sigma_m, "Recording noise: drifting bias sigma per axis, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  command.add_option("--drop", noise.drop_probability, "Recording noise: probability that a sample is lost")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  command.add_flag(
      "!--no-driver-behaviour", noise.driver.enabled,
      "Record SUMO's path as it is: no in-lane wander, corner cutting or cut tracks (scenarios/README.md)");
}

}  // namespace actseq::cli
