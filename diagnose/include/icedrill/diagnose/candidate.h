// Candidate explanations of a mismatch: each optional heat term of PHYSICS.md §3 switched on
// with its own 1–2 parameters, and each miscalibration of an existing parameter, all named by
// scenario dotted paths. Candidates in one declared group (docs/diagnose.md) are ones a
// recording of bit/sample temperatures cannot tell apart; the answer then names the group.
#pragma once

#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/simulator.h"

namespace icedrill::diagnose {

struct CandidateParameter {
  std::string path;                 // dotted scenario path
  std::string unit;                 // as written in the scenario
  double lower = 0.0, upper = 1.0;  // search bounds
  bool log_scale = false;           // search in log(value) (bounds must be > 0)
};

struct Candidate {
  std::string name;   // e.g. "convection"
  std::string kind;   // "heat_term" or "miscalibration"
  std::string group;  // declared indistinguishable group, or "" when none
  std::string description;
  std::vector<std::string> terms;  // heat terms it switches on (engine term-registry names)
  ParameterSet fixed;              // values set with it (e.g. heat.friction.partition = "fixed")
  std::vector<CandidateParameter> parameters;  // 0–2 fitted parameters

  // Every path the candidate touches.
  std::vector<std::string> paths() const;
  void validate() const;  // InternalError for malformed library entries
  core::Json to_json() const;
};

// The built-in library (docs/diagnose.md lists it with the reasons for each range).
std::vector<Candidate> default_candidate_library();
// Candidates named in a comma-separated list ("all" or "" = the whole library); InputError
// naming an unknown candidate and listing the known ones.
std::vector<Candidate> select_candidates(const std::vector<Candidate>& library,
                                         const std::string& list);
// A library file: {"schema_version": 1, "candidates": [{name, kind, group, description,
// terms: [name], fixed: {path: value}, parameters: [{path, unit, lower, upper, log_scale}]}]}.
std::vector<Candidate> parse_candidate_library(const core::Json& doc, const std::string& source);

}  // namespace icedrill::diagnose
