// The narrow interface through which a diagnosis re-simulates: a set of scenario parameter
// overrides (dotted paths, as in campaign maps) in, temperature series per sensor out. The
// engine adapter (thermal lanes or thermal replay of a stored mechanical trace) implements it;
// so does the lumped test model in tests/diagnose. Diagnose never sees the engine otherwise.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/series.h"

namespace icedrill::diagnose {

// Dotted scenario path → value (numbers in the scenario's own units; switches as booleans or
// strings, e.g. {"heat.convection.enabled": true}).
using ParameterSet = std::map<std::string, core::Json>;

// One re-simulation request: heat terms to switch on in addition to the scenario's own
// `heat.terms` (names of the engine's term registry, e.g. "convection"), and values to set.
struct SimSettings {
  std::vector<std::string> enable_terms;
  ParameterSet values;
  bool empty() const { return enable_terms.empty() && values.empty(); }
};

class Simulator {
 public:
  virtual ~Simulator() = default;
  // The baseline scenario with `settings` applied. Must be deterministic.
  virtual Series run(const SimSettings& settings) = 0;
  // Several settings at once: an engine adapter runs them as thermal lanes of one mechanical
  // run (or one replay); the default just loops.
  virtual std::vector<Series> run_batch(const std::vector<SimSettings>& sets) {
    std::vector<Series> out;
    out.reserve(sets.size());
    for (const auto& s : sets) out.push_back(run(s));
    return out;
  }
  // Whether the simulator understands a path (a candidate it cannot apply is skipped, with a
  // note in the report, rather than silently fitted as a no-op).
  virtual bool supports(const std::string& path) const = 0;
  virtual bool supports_term(const std::string& term) const = 0;
  virtual std::string describe() const = 0;
};

}  // namespace icedrill::diagnose
