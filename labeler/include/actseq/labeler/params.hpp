// Every parameter of the labeler in one struct, with the paper's defaults, validation and JSON round trip.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

namespace actseq::labeler {

// Shape of the lateral motion a lane change is fitted with (ActionParams::lane_change_profile).
enum class LateralProfile {
  constant_rate,  // straight ramp between the two lane centres (SUMO's continuous lane change moves like this)
  cosine,         // smooth S-curve (zero lateral speed at both ends), closer to many human lane changes
};
std::string_view to_string(LateralProfile profile);

// Trajectory smoothing: Kalman filter + RTS smoother, constant acceleration, white-noise jerk (paper sec. III-A).
struct SmootherParams {
  // Position measurement noise (1 sigma, each axis). 0.3 m is the detector-like noise the SUMO recordings carry.
  double measurement_sigma_m = 0.3;
  // Power spectral density of the white-noise jerk (m^2/s^5, per axis). 3 lets the smoothed velocity follow a
  // SUMO lane change's lateral speed onset (a step of ~1 m/s) within ~0.3 s while 0.3 m noise averages out.
  double jerk_psd_m2ps5 = 3.0;
  // Prior of the first sample: speed and acceleration unknown (urban traffic: |v| < 20 m/s, |a| < 4 m/s^2).
  double initial_velocity_sigma_mps = 15.0;
  double initial_acceleration_sigma_mps2 = 3.0;

  void validate() const;
};

// Lane assignment: HMM over the lanes near the trajectory, Viterbi (paper sec. III-B).
struct LaneAssignmentParams {
  double candidate_radius_m = 5.0;  // paper: lanes closer than 5 m are hidden states
  // Transition weights (not normalised; the paper's "negative transition costs").
  double stay_weight = 1.0;
  double successor_weight = 1.0;
  double predecessor_weight = 0.5;
  double neighbour_weight = 0.3;
  double unconnected_weight = 0.001;  // the paper's alpha: a path that needs it is not labelable
  // Two links in one step (a lane shorter than the step's travel is skipped, e.g. short SUMO internal lanes or
  // a gap in the samples): successor-of-successor, neighbour-of-successor, successor-of-neighbour, weight =
  // product of the two links. Allowed when the skipped lane is shorter than speed * dt + two_hop_slack_m.
  bool allow_two_hops = true;
  double two_hop_slack_m = 1.0;
  // Emission: Gaussian in the distance to the centerline (the distance beyond a lane end counts).
  double lateral_sigma_m = 1.0;
  // Emission, beyond the paper: heading agreement kappa * (cos(velocity heading - lane heading) - 1), faded in
  // linearly between the two speeds (the heading of a slow vehicle is noise). false = the paper's model.
  bool use_heading = true;
  double heading_kappa = 4.0;
  double heading_min_speed_mps = 1.0;
  double heading_full_speed_mps = 3.0;
  // Where the lane of a step is looked up: this far ahead of the tracked point along the smoothed path. 0 = at the
  // tracked point, the vehicle centre of Argoverse and of our SUMO truth (sim/ times lanes and turns at the centre).
  // Half a length (e.g. 2.5 m) suits truth timed at the front bumper, SUMO's own convention.
  double lookahead_m = 0.0;
  double lookahead_max_time_s = 1.0;
  // Steps with no lane within candidate_radius_m: runs up to this long keep the lane of the steps around them
  // (a detector glitch); a longer run makes the track not labelable (off the map).
  int max_off_map_steps = 2;
  // Alpha means "no connected lane sequence explains the track" (issue 9), not "one jump was cheaper than a few
  // steps off the connected lane": when the best path needs an unconnected transition, the best fully connected
  // path over the same candidates is taken instead if it keeps every step's lane query point within
  // connected_max_outside_m beyond its lane's half width, leaves the lane for at most connected_max_outside_s in a
  // row, and never drives against its lanes (wrong_way_min_s). 2 m: drivers cutting a corner or drifting between
  // two overlapping lanes that fork from one predecessor run 2-3.5 m from the connected lane's centre (up to 1.75 m
  // outside a 3.5 m lane), while a lane of a road with no link is 3.5 m or more away for as long as the vehicle
  // drives on it; 2 s: a corner cut or a drift across a fork is outside the lane for about a second, the vehicle
  // on an unlinked lane beside its own for the rest of the track. A per-step bound rather than a log-likelihood gap:
  // the gap grows with track length, the bound means the same on a 5 s window and a whole track. The fallback runs
  // only on tracks whose best path is unconnected (normal tracks cost the same). false = the paper's rule.
  bool connected_fallback = true;
  double connected_max_outside_m = 2.0;
  double connected_max_outside_s = 2.0;
  // A path that drives against its lanes (the smoothed velocity more than 90 degrees off the lane's heading, at
  // heading_full_speed_mps or faster, for at least this long in a row) is not labelable: wrong-way driving, or a
  // vehicle that turned round explained by the lane it came on (predecessor links let a path run backwards).
  // Reason wrong_way: no lane sequence in the direction of travel explains the track. 0 = no such check (the
  // rule before issue 9, which labelled wrong-way driving cruise); the fallback refuses a path with any step against
  // its lane either way.
  double wrong_way_min_s = 0.5;
  // A standing vehicle is one observation, not hundreds (issue 24): on a run of N consecutive steps whose smoothed
  // speed is below standing_speed_mps, each step's emission counts 1 / N, so the whole stand weighs as one step.
  // Without it a left-turner waiting 30 s at SUMO's internal waiting point (0.2-0.6 m from the straight lane that
  // shares its entry) piles up 300 nearly identical samples, and a drifting 0.2 m detector bias towards the straight
  // lane outweighs the topology (the straight lane has no edge to the turn's second part): c instead of tl for the
  // whole wait. 0.5 m/s: a standing car's smoothed speed under 0.3 m noise stays below it, creeping queues move
  // faster. 0 = every step counts fully (the rule before issue 24).
  double standing_speed_mps = 0.5;
  // The HMM's models by name (lane_models.hpp: make_lane_models, the one place they are built). "lateral_heading" is
  // the emission above, "graph" the transition weights above. JSON holds them only when they are not these defaults,
  // so the configs, dataset manifests and labeler reports of the default models keep their bytes.
  std::string emission_model = "lateral_heading";
  std::string transition_model = "graph";

  void validate() const;
};

// Action extraction from the lane path (paper sec. III-C).
struct ActionParams {
  LateralProfile lane_change_profile = LateralProfile::constant_rate;
  // A lane change is fitted as a lateral move between the two lane centres taking this long at most / at least.
  double lane_change_min_duration_s = 0.8;
  double lane_change_max_duration_s = 10.0;
  // Prior on the vehicle's offset from a lane centre while it keeps its lane (drivers, map error).
  double lane_level_sigma_m = 0.4;
  // The fit's yaw term (LateralFitProblem::yaw_lever_s = this / speed): the centre lags the front's lateral move by
  // the yaw of a car this far from its front (half a 5 m car). SUMO's centre does (it starts and stops moving with
  // the front, slower in the first half), and the SUMO truth times a lane change by the front's lateral speed.
  // 0 = the centre's own move is fitted.
  double yaw_lag_half_length_m = 2.5;
  // Grid of the extent fit: coarse step, then refinements around the best pair (each up to 5x finer) down to
  // fit_fine_step_s. The cost is smooth on the scale of a lane change's corners (~0.3 s at 0.3 m noise).
  double fit_coarse_step_s = 0.25;
  double fit_fine_step_s = 0.02;
  // A lane change cut by the start or end of the track (no lane switch in it, the vehicle arrives from or heads
  // to a neighbour lane) is labelled when the lateral fit beats "keeps its lane" by this many nats (log-likelihood
  // ratio), moves at lane-change speed (min_lateral_speed_mps: 0.6 m/s, below SUMO's slowest, 3.2 m in 5 s;
  // drivers drifting inside their lane move ~0.5 m/s; it was 0.35 before issue 9), and the track's edge is off
  // the lane centre by at least partial_min_offset_m (smoothed). 0.9 m (0.25 before issue 9): in-lane wander of up
  // to 0.5 m on a detector bias of ~0.2 m reaches ~0.7-0.9 m, and at 0.25 m 2-5 of 544 wander-only 5 s windows got
  // ll/lr; at 0.9 m, on the realistic SUMO recordings, lane-change and turn F1 rose by 0.1-1.5 points.
  double partial_min_gain_nats = 12.0;
  double min_lateral_speed_mps = 0.6;
  double partial_min_offset_m = 0.9;
  // And it leaves the lane rather than wandering in it: the fitted move's part inside the track covers at least
  // partial_min_share of the distance between the two lane centres (0.3: 1.05 m of a 3.5 m lane). Where the own
  // lane bends towards the offset's side by more than partial_bend_min_deg over that part (corner cutting pulls
  // cars to the inside), the share is partial_bend_min_share (0.5: the centre reaches the lane line). Shares in
  // [0, 1], the angle in [0, 180]; shares 0 (and the speed 0.35) = the rule before issue 9.
  double partial_min_share = 0.3;
  double partial_bend_min_deg = 10.0;
  double partial_bend_min_share = 0.5;
  // A step on a turn lane is tl / tr only where the turn is backed by what the vehicle covers (issue 9): on each run
  // of consecutive steps on turn lanes of one direction, the lanes' heading change over the part of them the vehicle
  // covers, or its own yaw change (smoothed velocity heading, only at lanes.heading_full_speed_mps and faster, where
  // it can be trusted), reaches turn_min_heading_deg in the turn's direction; or the run covers a whole turn lane
  // (entered at its start, left at its end), however short. A track that starts on a turn lane's straight tail, or
  // ends on its straight head, or at successors fanning out of one point, never turned: cruise. In [0, 180] degrees;
  // 0 = every step on a turn lane is a turn (the rule before issue 9).
  double turn_min_heading_deg = 10.0;
  // Runs the vehicle covers less than turn_min_run_m of (its smoothed path) keep the lanes' label: too little of the
  // lane to tell its straight ends from the turn. The SUMO truth calls every step on a turn's internal lane a turn,
  // straight ends included, and 5 s windows cut there all the time: on the realistic recordings (0.3 m, seeds 1-2,
  // 300 s) window F1 tl / tr fell by up to 2.8 / 1.9 points at 4 m, 1.5 / 1.5 at 6 m (irregular's long straight
  // junction lanes), 0 at 8 m, against no evidence rule. 0 = every run needs its evidence.
  double turn_min_run_m = 6.0;
  // Unless the lane's shape says the covered part is a straight end (issue 24), with turn_short_run_min_share > 0:
  // such a short run then keeps the label only if the lanes turn over the covered part by at least this share of
  // what they turn on average over as many metres (their total turn x covered length / their length), or the run
  // covers a whole turn lane. A track seen only on the first or last few metres of an AV2 junction lane, whose
  // straight head or tail carries none of its turn, is then cruise: 0.5 agrees with the reader on 97.5 % of the
  // runs of tests/fixtures/labeler_turn_edges (60.6 % at 0). In [0, 1]; 0 = the rule before issue 24.
  // It applies to runs on lanes whose turn the map derived from their shape (map::Lane::turn_from_shape: Argoverse
  // 2), where a straight head is drawn lane and not turn. On turns the map declares (SUMO, Argoverse 1) it applies
  // only with turn_short_run_declared_turns, off by default: the SUMO truth calls every step on a turn's internal
  // lane a turn and SUMO's internal lanes are coarse polylines (3-5 points; a left turn's first part is a
  // near-straight 4 m piece up to the waiting point): there, at 0.5, 5 s window F1 tl / tr on the realistic
  // recordings fell 98.2 / 96.2 -> 93.9 / 92.6 (intersection4) and tl 85.2 -> 68.7 (priority_pair), whole tracks
  // unchanged (results/labeler/issue24/README.md).
  double turn_short_run_min_share = 0.5;
  bool turn_short_run_declared_turns = false;

  void validate() const;
};

// What makes a track labelable at all, before any model runs.
struct TrackParams {
  int min_samples = 2;
  double min_duration_s = 1.0;
  // Two consecutive samples further apart than this make the track not labelable: the step across the gap would
  // get one label for maneuvers nobody saw (a 10-year gap was labelled straight through before). 5 s, the length of
  // an Argoverse 1 file, changes nothing on Argoverse or on the SUMO recordings (their drops are 0.1-0.5 s).
  double max_gap_s = 5.0;
  // A track that leaves an Argoverse log map's crop edge (the lane map ends, the road goes on) has a run of steps
  // with no lane within lanes.candidate_radius_m longer than lanes.max_off_map_steps at its start and/or end. false
  // (the paper's rule): the whole track is not labelable (off the map). true: the on-map part is labelled as a track
  // of its own (smoothed with the whole track), the cut steps get no lane and no action, and TrackLabels::map_cut
  // says where the cut is. Off the map in the middle, or an on-map part shorter than min_duration_s, stays off_map.
  bool label_on_map_part = false;

  void validate() const;
};

struct LabelerParams {
  SmootherParams smoother;
  LaneAssignmentParams lanes;
  ActionParams actions;
  TrackParams track;

  // Throws ConfigError naming the first bad parameter by its JSON key ("lanes.neighbour_weight ...").
  void validate() const;
};

// JSON layout: {"smoother": {...}, "lanes": {...}, "actions": {...}, "track": {...}}; keys as the field names
// (lanes.emission_model and lanes.transition_model only when not the default).
nlohmann::json to_json(const LabelerParams& params);
// Missing keys keep their defaults; unknown keys and wrong types are ConfigErrors naming the key. Validates.
LabelerParams labeler_params_from_json(const nlohmann::json& json, const std::string& source = "labeler config");
LabelerParams load_labeler_params(const std::filesystem::path& path);
// One "section.key=value" override (value parsed as JSON, bare words as strings): --set lanes.use_heading=false.
void apply_param_override(LabelerParams& params, std::string_view assignment);

}  // namespace actseq::labeler
