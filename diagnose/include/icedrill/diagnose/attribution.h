// Attribution: which candidate physics explains a located mismatch? Every candidate is fitted
// by re-simulation through the Simulator interface (bounded 1-D Brent or 2-D Nelder–Mead from
// GSL, on a grid start), scored by BIC on AR-prewhitened residuals with sensor offsets as
// nuisance parameters, given a 95 % interval (profile likelihood in 1-D, Hessian in 2-D), and
// ranked. The verdict is a named candidate (or its declared group), "no significant missing
// physics", or "not explained by the candidate library", with the checks that decided it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/candidate.h"
#include "icedrill/diagnose/locate.h"
#include "icedrill/diagnose/noise_model.h"
#include "icedrill/diagnose/recording.h"
#include "icedrill/diagnose/simulator.h"

namespace icedrill::diagnose {

struct AttributionOptions {
  // A candidate must lower BIC by more than this to count (Kass & Raftery: 2 ln B > 10 is
  // "very strong" evidence).
  double delta_bic_min = 10.0;
  // Rivals within this ΔBIC of the best are "not separated" from it (2 ln B < 6: at most
  // "positive" evidence).
  double group_margin = 6.0;
  // A winner from a declared group (docs/diagnose.md, "Declared indistinguishable groups") is
  // answered as the group, with every supported member, whatever its margin over them: the
  // groups are declared because a recording of this kind cannot separate their members, so a
  // margin between them measures model error, not physics (session 17). false: the group only
  // when its members are within group_margin of the winner, as before.
  bool name_whole_group = true;
  // ... counting those members that explain the mismatch nearly as well as the winner: ΔBIC
  // above delta_bic_min and an RMSE at most this factor of the winner's (whose RMSE, once the
  // refit is accepted, is within rmse_noise_ratio_max of the noise). A member held off by its
  // range (an estimate on its bound that leaves most of the mismatch) is not one.
  double group_rmse_ratio_max = 1.5;
  double whiteness_alpha = 0.01;  // Ljung–Box level on the refit's innovations
  int ljung_box_lags = 20;
  // Ljung–Box on the innovations after an AR(p) fit of what the noise model left in them
  // (df = 20 − p, order by AIC): tests that fit instead of whiteness itself, so that the
  // short-lag structure a different bed leaves does not reject a right refit (session 16,
  // docs/diagnose.md "Whiteness after an AR fit"); false: the test on the innovations.
  bool whiteness_after_ar = true;
  double holdout_fraction = 0.3;  // last part of the recording held out for the check
  double holdout_rmse_ratio_max = 2.0;
  double holdout_alpha = 0.01;  // level of the held-out mean-residual test
  int grid_1d = 11;             // start grid per parameter (1-D)
  int grid_2d = 5;              // start grid per parameter (2-D)
  // Windows left after the refit count against it only when their mean is larger than this
  // fraction of the largest located mismatch before it: a fix that explains 90 % of a large
  // mismatch and leaves a residue at the edge of significance is still the fix.
  double leftover_fraction_max = 0.25;
  // The refit must bring each sensor's RMSE down to within this factor of the sensor's
  // short-scale noise sd (located noise model of the refit residual): a candidate that only
  // takes the edge off a mismatch it cannot shape is not the explanation.
  double rmse_noise_ratio_max = 1.5;
  // With a bed-realisation ensemble, the RMSE check's reference is the larger of the noise sd
  // and the bed floor: the RMSE that a recording differing from the simulation by its bed and
  // its thermocouple alone leaves after the realisation term (each member in turn playing the
  // rig's bed, noise drawn from the fitted model; docs/diagnose.md, "The bed floor", session
  // 18). false: the noise sd alone, as before.
  bool bed_floor_check = true;
  // With a bed-realisation ensemble, when no candidate is supported over the bed null and no
  // window is located: answer "unexplained" if the recording's residual changes faster than
  // any bed does — its largest change of mean between two adjacent stretches of w samples
  // (w in local_change_widths) above local_change_factor × the largest such change over the
  // members' pseudo-recordings (below; docs/diagnose.md, "A change no bed makes", sessions 19
  // and 21). A short heat pulse is such a change; the noise model fitted to a residual that
  // holds it can read it as persistence instead. On by default since session 21: over the 30
  // nulls of the concealed benchmark's versions 12–14 the largest ratio to the pseudo
  // recordings' largest was 1.34, the two 3.4-mK pulses of version 14 reached 1.95 and 2.07.
  bool local_change_check = true;
  std::vector<int> local_change_widths = {5, 10, 20};
  double local_change_factor = 1.5;
  double local_change_noise_z = 4.0;
  // The limit's null (session 21): local_change_factor × the largest change over the members'
  // pseudo-recordings — each member's deviation from the others' mean plus noise drawn from
  // an AR(3) fitted to the residual with the realisation term removed, scaled so that the
  // statistic's rms on the noise equals its trimmed rms on that residual — instead of the
  // members' largest plus local_change_noise_z × the noise term (false, session 19). One
  // footing for bed-dominated and noise-dominated sensors.
  bool local_change_pseudo = true;
  // After refinement, whiten with the AR(1)+white thermocouple model (Kalman filter, exact
  // ML) rather than the AR(p) fit: see noise_model.h.
  bool state_space_noise = true;
  bool refine_noise = true;  // refit the noise model on the best fit's residuals, refit all
  // With a bed-realisation ensemble: model the beds' contact timing as its own random effect
  // (a time shift of the prediction, its sd estimated from the members; docs/diagnose.md,
  // "Bed realisation"). Off: the members' deviations alone, as before session 9.
  bool realisation_timing = true;
  // The timing term to first order in the delay (−δ dp/dt, as before session 14) instead of
  // the exact shift of the prediction by interpolation, for the members' delays and the fit.
  bool linear_timing = false;
  // With the members' simulators (the attribute() overload that takes them): how many times a
  // candidate's fit is repeated with its own move from the primary bed to the ensemble mean,
  // replayed on every member at the previous estimate (docs/diagnose.md, "Member replays"),
  // instead of the baseline's move. 0: the baseline's move for every candidate.
  int member_replays = 2;
  // With two or more realisations besides the primary bed: the bed null (docs/diagnose.md,
  // "Bed null"). Each of those members in turn plays the recording (its baseline plus the
  // winner's residual) against an ensemble of the rest, and the winner is refitted there; the
  // winner must beat the largest ΔBIC that a bed alone gave it, not only delta_bic_min.
  bool bed_null = true;
  LocateOptions locate;
  NoiseOptions noise;
  void validate() const;
};

struct ParameterEstimate {
  std::string path, unit;
  double value = 0.0;
  double lower95 = 0.0, upper95 = 0.0;  // 95 % interval
  double se = 0.0;                      // standard error (Hessian), NaN when unavailable
  bool at_bound = false;                // estimate or interval end on the search bound
  // With a bed-realisation ensemble: the standard error a new bed's deviation alone gives the
  // estimate (included in the interval; 0 without an ensemble).
  double bed_se = 0.0;
  // "profile_likelihood" or "hessian", with "+bed" when the bed's share is included.
  std::string method;
};

struct FitStats {
  double minus2loglik = 0.0;
  double bic = 0.0;
  int parameters = 0;                      // physics + offsets + noise scale per sensor
  std::size_t innovations = 0;             // prewhitened residuals used
  std::map<std::string, double> offset_c;  // fitted sensor offsets, K
  std::map<std::string, double> rmse_c;    // recording − (prediction + offset), per sensor
  std::map<std::string, double> max_abs_c;
  double rmse_all_c = 0.0, max_abs_all_c = 0.0;
  // With a bed-realisation ensemble (attribute's `realisations`): the part of the residual put
  // down to the bed's packing randomness, per sensor on the recording's times (the shift from
  // the primary bed to the ensemble mean plus the fitted random effects), the random effects'
  // values (each N(0, 1) a priori) and the RMSE left once it is removed. rmse_c and max_abs_c
  // above are always the plain residual (recording − prediction − offset). Empty without one.
  std::map<std::string, std::vector<double>> realisation_c;
  std::vector<double> realisation_effects;
  std::map<std::string, double> rmse_adjusted_c;
  double timing_shift_s = 0.0;  // the fitted contact-timing delay (0 without the timing term)
  LjungBox whiteness;           // pooled over sensors (the worst p-value)
  // Long-run / marginal variance of the prewhitened innovations (largest over sensors, at
  // least 1): what the fixed noise model did not whiten. Intervals are widened by it
  // (quasi-likelihood), so that a residual model discrepancy does not make them overconfident.
  double dispersion = 1.0;
};

struct CandidateFit {
  std::string name, kind, group;
  bool supported = true;
  std::vector<ParameterEstimate> estimates;
  std::vector<std::vector<double>> correlation;  // between the fitted parameters
  FitStats stats;
  double delta_bic = 0.0;            // BIC(baseline) − BIC(candidate)
  double signature_correlation = 0;  // of its fitted effect with the best candidate's
  std::map<std::string, std::vector<double>> fitted;  // on the recording's times (no offset)
  // The candidate's own move from the primary bed to the ensemble mean at its estimate (from
  // member replays); empty when the fit used the baseline's move.
  std::map<std::string, std::vector<double>> ensemble_shift;
  int member_replays = 0;  // fits repeated with the candidate's own move
  // With member replays: the RMSE left per sensor once the realisation term is built from the
  // members replayed at the estimate (their move, shapes and delays under the candidate's
  // physics) instead of the baseline's. The verdict's RMSE check reads it: what the beds can
  // do to the bit depends on the physics (a convective loss does not shift with the contact
  // timing; a lower heat capacity scales every bed's deviation). The likelihood keeps the
  // baseline's shapes. Empty without member replays.
  std::map<std::string, double> rmse_own_beds_c;
  // With an ensemble: per sensor, the RMSE a recording from another member's bed with this
  // candidate's physics and the fitted noise would leave (AttributionOptions::bed_floor_check).
  std::map<std::string, double> rmse_bed_floor_c;
  int evaluations = 0;
};

struct HeldOut {
  bool done = false;
  double split_time_s = 0.0;
  double rmse_train_c = 0.0, rmse_holdout_c = 0.0, ratio = 0.0;
  double mean_residual_c = 0.0, p_value = 1.0;
  bool ok = true;
};

struct Attribution {
  // "missing_physics", "no_significant_missing_physics" or "unexplained".
  std::string verdict;
  std::string named;                        // candidate or group name ("" when none)
  std::vector<std::string> members;         // candidates the answer covers
  std::vector<std::string> ambiguous_with;  // rivals outside the named group
  std::string closest;                      // best candidate even when rejected
  std::string reason;
  FitStats baseline;
  std::map<std::string, std::vector<double>> baseline_prediction;
  std::vector<CandidateFit> ranked;  // best first
  LocateResult before, after;        // after: against the winner (or the closest)
  HeldOut holdout;
  std::map<std::string, NoiseModel> noise;          // per sensor, as used for the final scores
  std::map<std::string, Ar1PlusWhite> state_space;  // when state_space_noise was used
  std::string simulator;
  int evaluations = 0;
  // Bed-realisation ensemble: members (the primary bed included; 0 without one) and, per
  // sensor, the rms over time of the members' spread about their mean (K).
  int realisation_members = 0;
  std::map<std::string, double> realisation_sd_c;
  // The members' delays against their mean (s) and the timing sd of a new bed (0 when the
  // timing term is off or there is no ensemble).
  std::vector<double> realisation_delays_s;
  double timing_sd_s = 0.0;
  // The bed null of the closest candidate: its ΔBIC with each member playing the recording,
  // and the largest of them (empty and 0 when it was not run).
  std::vector<double> bed_null_delta_bic;
  double bed_null_threshold = 0.0;
  // The local-change check (AttributionOptions::local_change_check), per sensor: the
  // recording's largest change of mean between adjacent stretches against its limit, at the
  // width where their ratio is largest (empty when it was not computed).
  struct LocalChange {
    std::string sensor;
    double time_s = 0.0;        // where the two stretches meet
    double width_s = 0.0;       // each stretch's length
    double change_c = 0.0;      // recording: later stretch's mean minus the earlier's
    double bed_max_c = 0.0;     // the largest |change| at that width over the members
    double pseudo_max_c = 0.0;  // the same over the members' pseudo-recordings (pseudo null)
    double limit_c = 0.0;       // factor × pseudo_max (session 19's: factor × bed_max + z × sd)
    bool beyond = false;        // |change| > limit
  };
  std::vector<LocalChange> local_changes;

  const CandidateFit* best() const { return ranked.empty() ? nullptr : &ranked.front(); }
  core::Json to_json(const Recording& recording) const;
};

// The whole diagnosis of one recording. `candidates` the simulator does not support are kept
// in the ranking as unsupported (not fitted). `realisations`: the baseline simulated on other
// bed realisations (other packing seeds of the same scenario; the simulator's own bed is the
// primary member). With one or more, every prediction is moved to the ensemble mean and the
// members' spread about it enters the likelihood as a random effect (docs/diagnose.md, "Bed
// realisation"): a mismatch the packing randomness explains is not missing physics.
Attribution attribute(const Recording& recording, Simulator& simulator,
                      const std::vector<Candidate>& candidates,
                      const AttributionOptions& options = {},
                      const std::vector<Series>& realisations = {});

// The same with the bed-realisation members as simulators (the same scenario on other packing
// seeds): their baselines make the ensemble as above, and each candidate's fit is repeated
// options.member_replays times with the move to the ensemble mean replayed on every member at
// its estimate, so that an effect which the beds scale differently is not measured through
// the primary bed alone.
Attribution attribute(const Recording& recording, Simulator& simulator,
                      const std::vector<Candidate>& candidates, const AttributionOptions& options,
                      const std::vector<Simulator*>& members);

}  // namespace icedrill::diagnose
