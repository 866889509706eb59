// --ego-policy and friends for `actseq replay`.
#include "ego_options.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "actseq/core/error.hpp"

namespace actseq::cli {

void add_ego_options(CLI::App& command, EgoCliArgs& args) {
  command
      .add_option("--ego-policy", args.policy,
                  "Control the ego: default (SUMO drives, metrics only), prediction (open the gap when a neighbour "
                  "ahead in an adjacent lane is predicted to cut in), oracle (the same from the lane changes of a "
                  "default-policy replay, --oracle-reference); writes ego.json, ego_series.csv, lane_changes.csv")
      ->check(CLI::IsMember({"default", "prediction", "oracle"}));
  command
      .add_option("--cut-in-threshold", args.gap.cut_in_threshold,
                  "Cut-in probability within 3 s that makes the ego open the gap")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 1.0));
  command
      .add_option("--target-time-gap", args.gap.target_time_gap_s,
                  "Time gap (s) the ego opens to a neighbour about to cut in")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 4.0));
  command.add_option("--max-decel", args.gap.max_decel_mps2, "Strongest deceleration (m/s^2) the gap opening asks for")
      ->capture_default_str()
      ->check(CLI::Range(0.3, 3.0));
  command
      .add_option("--look-behind", args.gap.max_behind_m,
                  "Also watch neighbours in an adjacent lane whose front is up to this far behind the ego's, metres "
                  "(a faster car merging beside the ego)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 30.0));
  command
      .add_option_function<std::string>(
          "--gap-decision", [&args](const std::string& text) { args.gap.decision = *replay::parse_gap_decision(text); },
          "How the ego acts on a predicted cut-in: open (slow for every expected cut-in, every step, as issue #12) or "
          "yield (only for a car already closer than the target time gap, then hold the opened gap until it is in)")
      ->default_str("open")
      ->check(CLI::IsMember({"open", "yield"}));
  command.add_flag("--geometric-adjacency", args.gap.geometric_adjacency,
                   "Also watch neighbours beside the ego by position (on a ramp, inside a merge junction), not only "
                   "on the next lane of the same edge");
  command
      .add_option("--oracle-delay", args.degradation.delay_s,
                  "Degraded oracle: it learns of each lane change this many seconds later (0-3)")
      ->check(CLI::Range(0.0, 3.0));
  command
      .add_option("--oracle-miss", args.degradation.miss_share,
                  "Degraded oracle: this share of the lane changes is never known (0-1)")
      ->check(CLI::Range(0.0, 1.0));
  command
      .add_option(
          "--oracle-false-alarms", args.degradation.false_alarms_per_change,
          "Degraded oracle: made-up lane changes of any vehicle the ego looks at, this many times as often as the "
          "true ones (0-5)")
      ->check(CLI::Range(0.0, 5.0));
  command.add_option("--oracle-seed", args.degradation.seed, "Seed of the degraded oracle's draws")
      ->capture_default_str();
  command.add_option("--oracle-reference", args.oracle_reference,
                     "lane_changes.csv of a --ego-policy default replay of the same scenario, seed and ego (oracle)");
}

std::optional<replay::EgoRunOptions> ego_run_options(const EgoCliArgs& args) {
  if (args.policy.empty()) {
    if (!args.oracle_reference.empty()) throw ConfigError("--oracle-reference needs --ego-policy oracle");
    return std::nullopt;
  }
  const std::optional<replay::EgoPolicy> policy = replay::parse_ego_policy(args.policy);
  if (!policy) throw ConfigError(fmt::format("--ego-policy {}: expected default, prediction or oracle", args.policy));
  replay::EgoRunOptions options;
  options.policy = *policy;
  options.gap = args.gap;
  if (*policy == replay::EgoPolicy::oracle) {
    if (args.oracle_reference.empty())
      throw ConfigError("--ego-policy oracle needs --oracle-reference (lane_changes.csv of a default-policy replay)");
    options.reference_file = args.oracle_reference;  // read by the replay after its path checks
    options.degradation = args.degradation;
  } else if (!args.oracle_reference.empty()) {
    throw ConfigError("--oracle-reference is only for --ego-policy oracle");
  } else if (args.degradation.degrades()) {
    throw ConfigError("--oracle-delay, --oracle-miss and --oracle-false-alarms are only for --ego-policy oracle");
  } else if (args.degradation.seed != replay::OracleDegradation{}.seed) {
    throw ConfigError("--oracle-seed is only for --ego-policy oracle");
  }
  options.validate();
  return options;
}

void print_ego_run(const replay::EgoRunReport& report, const std::filesystem::path& dir) {
  const replay::EgoMetrics& m = report.metrics;
  const auto seconds = [](const std::optional<double>& v) { return v ? fmt::format("{:.2f} s", *v) : "-"; };
  std::fprintf(stderr,
               "ego %s (%s): %zu hard-braking events, min time gap %s (%s after cut-ins), travel time %s, "
               "%zu cut-ins, %zu interventions; wrote %s\n",
               report.ego_id.c_str(), std::string(replay::to_string(report.policy)).c_str(), m.hard_braking_events,
               seconds(m.min_time_gap_s).c_str(), seconds(m.min_time_gap_after_cut_in_s).c_str(),
               seconds(m.travel_time_s).c_str(), report.cut_ins.size(), report.interventions.size(),
               (dir / "ego.json").c_str());
}

}  // namespace actseq::cli
