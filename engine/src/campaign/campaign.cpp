// Campaign planning (grouping design points into mechanical runs and lanes), the resume
// journal and the results table.
#include "icedrill/engine/campaign/campaign.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "campaign_internal.h"
#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/progress.h"
#include "icedrill/engine/scenario.h"

namespace icedrill::engine::campaign {
namespace fs = std::filesystem;
namespace {

constexpr int kJournalSchemaVersion = 1;

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

std::string num_name(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", t);
  return b;
}

// Fixed formatting, so a resumed campaign's table is byte-identical to an uninterrupted one's
// (the journal stores doubles exactly, so the same digits come out).
std::string cell(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

using detail::run_name;

core::Json num_json(double v) {
  return std::isfinite(v) ? core::Json(v) : core::Json(nullptr);
}
double json_num(const core::Json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> json_vec(const core::Json& j) {
  std::vector<double> v;
  for (const auto& x : j) v.push_back(json_num(x));
  return v;
}
core::Json vec_json(const std::vector<double>& v) {
  core::Json a = core::Json::array();
  for (double x : v) a.push_back(num_json(x));
  return a;
}

core::Json result_to_json(const GroupResult& r, int group) {
  core::Json j;
  j["schema_version"] = kJournalSchemaVersion;
  j["group"] = group;
  j["mean_torque_nm"] = num_json(r.mean_torque_nm);
  j["wall_time_s"] = r.wall_time_s;
  core::Json lanes = core::Json::array();
  for (const auto& l : r.lanes)
    lanes.push_back({{"name", l.name},
                     {"time_s", vec_json(l.time_s)},
                     {"bit_c", vec_json(l.bit_c)},
                     {"sample_c", vec_json(l.sample_c)},
                     {"sample_peak_c", num_json(l.sample_peak_c)},
                     {"ice_lost_kg", num_json(l.ice_lost_kg)},
                     {"frictional_heat_j", num_json(l.frictional_heat_j)},
                     {"drive_work_j", num_json(l.drive_work_j)},
                     {"torque_omega_work_j", num_json(l.torque_omega_work_j)}});
  j["lanes"] = lanes;
  return j;
}

// A journal entry's JSON; false when it does not match the run (a run then simply runs again).
bool parse_result(const core::Json& j, const GroupSpec& g, GroupResult& out) {
  if (j.value("schema_version", 0) != kJournalSchemaVersion || j.value("group", -1) != g.id)
    return false;
  GroupResult r;
  r.mean_torque_nm = json_num(j.at("mean_torque_nm"));
  r.wall_time_s = json_num(j.at("wall_time_s"));
  for (const auto& l : j.at("lanes")) {
    LaneSeries s;
    s.name = l.at("name").get<std::string>();
    s.time_s = json_vec(l.at("time_s"));
    s.bit_c = json_vec(l.at("bit_c"));
    s.sample_c = json_vec(l.at("sample_c"));
    s.sample_peak_c = json_num(l.at("sample_peak_c"));
    s.ice_lost_kg = json_num(l.at("ice_lost_kg"));
    // Journalled since these columns exist; an older journal's lanes read NaN (their run is
    // not made again for it).
    s.frictional_heat_j = json_num(l.value("frictional_heat_j", core::Json()));
    s.drive_work_j = json_num(l.value("drive_work_j", core::Json()));
    s.torque_omega_work_j = json_num(l.value("torque_omega_work_j", core::Json()));
    r.lanes.push_back(std::move(s));
  }
  if (r.lanes.size() != g.lane_names.size()) return false;
  for (std::size_t k = 0; k < r.lanes.size(); ++k)
    if (r.lanes[k].name != g.lane_names[k]) return false;
  out = std::move(r);
  return true;
}

// A journal entry; false when absent or unreadable (a run then simply runs again).
bool load_result(const fs::path& path, const GroupSpec& g, GroupResult& out) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  try {
    return parse_result(core::read_json_file(path.string()), g, out);
  } catch (const std::exception&) {
    return false;  // cannot happen with atomic writes; rerunning is always safe
  }
}

}  // namespace

double value_at(const std::vector<double>& t, const std::vector<double>& y, double at,
                const std::string& what) {
  if (t.empty() || t.size() != y.size())
    throw core::InternalError(what + ": the run recorded no probe series");
  // Probe records fall on the thermal step grid (a whole number of mechanical steps), so the
  // last one may sit up to a thermal step before the protocol's end: accept a time up to half
  // a probe interval past it (and 1e-6 s at least) and take the last value there.
  const double spacing = t.size() >= 2 ? t[t.size() - 1] - t[t.size() - 2] : 0.0;
  const double eps = std::max(1e-6, 0.5 * spacing);
  if (at < t.front() - eps || at > t.back() + eps)
    throw core::InputError(what + ": time " + num_name(at) + " s is outside the recorded " +
                               num_name(t.front()) + " .. " + num_name(t.back()) + " s",
                           "map times_s", "choose response times within the protocol's duration");
  if (at <= t.front()) return y.front();
  if (at >= t.back()) return y.back();
  std::size_t k = 1;
  while (t[k] < at) ++k;
  const double w = (at - t[k - 1]) / (t[k] - t[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}

std::vector<std::string> CampaignPlan::response_columns() const {
  std::vector<std::string> c;
  for (double t : map.times_s) c.push_back("bit_c@" + num_name(t) + "s");
  for (double t : map.times_s) c.push_back("sample_c@" + num_name(t) + "s");
  c.insert(c.end(), {"sample_peak_c", "ice_lost_kg", "mean_torque_nm", "frictional_heat_j",
                     "drive_work_j", "torque_omega_work_j"});
  return c;
}

core::Json CampaignPlan::manifest() const {
  core::Json j;
  j["schema_version"] = kManifestSchemaVersion;
  j["kind"] = "icedrill campaign";
  j["scenario_fingerprint"] = fingerprint_scenario;
  j["design_fingerprint"] = fingerprint_design;
  j["map_fingerprint"] = fingerprint_map;
  j["runs"] = groups.size();
  j["rows"] = rows.size();
  return j;
}

CampaignPlan plan_campaign(const CampaignOptions& opt) {
  CampaignPlan plan;
  plan.scenario = core::read_json_file(opt.scenario_path);
  const std::string& ssrc = opt.scenario_path;
  if (!plan.scenario.is_object() || !plan.scenario.contains("heat") ||
      !plan.scenario["heat"].is_object() || plan.scenario["heat"].value("enabled", true) == false)
    throw core::InputError("the scenario has no heat section (or heat.enabled is false)", ssrc,
                           "a campaign needs heat: add a \"heat\" section (docs/heat.md)");
  plan.map = read_parameter_map(opt.map_path);
  check_against_scenario(plan.map, plan.scenario, opt.map_path, ssrc);
  if (opt.replicate_seeds < 0 || opt.replicate_seeds > 1000)
    throw core::InputError(
        "--replicate-seeds " + std::to_string(opt.replicate_seeds) + " is out of range",
        "command line", "give 0 .. 1000");

  const std::string design_text = core::read_text_file(opt.design_path);
  plan.design = core::parse_csv(design_text, opt.design_path);
  const auto& design = plan.design;
  if (design.rows.empty())
    throw core::InputError("the design has no rows", opt.design_path,
                           "make one with icedrill design");
  for (const auto& h : design.header)
    if (h == "bed_seed" || h == "mechanical_run")
      throw core::InputError("the design has a column named '" + h + "', which results.csv adds",
                             opt.design_path, "rename that column");
  std::vector<std::size_t> col;
  for (const auto& b : plan.map.bindings) {
    auto c = design.find_column(b.factor);
    if (!c) {
      std::string have;
      for (const auto& h : design.header) have += (have.empty() ? "" : ", ") + h;
      throw core::InputError("the design has no column for mapped factor '" + b.factor + "'",
                             opt.design_path + " (map " + opt.map_path + ")",
                             "its columns are: " + have + "; fix the map or the design");
    }
    col.push_back(*c);
  }

  plan.fingerprint_scenario = fnv1a(plan.scenario.dump());
  plan.fingerprint_design = fnv1a(design_text);
  plan.fingerprint_map =
      fnv1a(plan.map.to_json().dump() + "|seeds=" + std::to_string(opt.replicate_seeds));

  const core::Json* seed_json = find_dotted(plan.scenario, plan.map.seed_path);
  const long long base_seed =
      (seed_json && seed_json->is_number_integer()) ? seed_json->get<long long>() : 1;

  // Values of every design row, in scenario units, range-checked.
  struct Point {
    std::vector<double> values;  // per binding, scenario units
    long long seed;
    bool replicate;
    std::size_t row;
  };
  std::vector<Point> points;
  for (std::size_t r = 0; r < design.rows.size(); ++r) {
    Point p{{}, base_seed, false, r};
    for (std::size_t b = 0; b < col.size(); ++b) {
      const double v = plan.map.bindings[b].to_scenario(design.number(r, col[b]));
      check_physical_range(plan.map.bindings[b].path, v,
                           design.where(r) + " column " + plan.map.bindings[b].factor);
      p.values.push_back(v);
    }
    points.push_back(p);
  }
  if (opt.replicate_seeds > 0) {
    // The centre point: point_type "center", else all coded columns zero.
    std::optional<std::size_t> centre;
    const auto pt = design.find_column("point_type");
    for (std::size_t r = 0; r < design.rows.size() && !centre; ++r) {
      if (pt && design.rows[r][*pt].rfind("center", 0) == 0) centre = r;
    }
    for (std::size_t r = 0; r < design.rows.size() && !centre; ++r) {
      bool all_zero = true, any = false;
      for (const auto& b : plan.map.bindings) {
        auto c = design.find_column(b.factor + "_coded");
        if (!c) continue;
        any = true;
        if (design.number(r, *c) != 0.0) all_zero = false;
      }
      if (any && all_zero) centre = r;
    }
    if (!centre)
      throw core::InputError("--replicate-seeds needs a centre point, and the design has none",
                             opt.design_path, "add centre points (icedrill design ... --center 1)");
    for (int k = 1; k <= opt.replicate_seeds; ++k)
      points.push_back({points[*centre].values, base_seed + k, true, *centre});
  }

  // Group by the mechanical values and the seed; within a group, one lane per distinct set of
  // thermal values (repeated points, e.g. centre replicates, share a lane: the simulator is
  // deterministic, so a second lane would only repeat the same numbers).
  std::map<std::string, int> group_of;
  std::vector<std::map<std::string, int>> lane_of;
  std::vector<std::vector<core::Json>> lane_sets;
  for (const auto& p : points) {
    core::Json mech = core::Json::array(), therm = core::Json::object();
    for (std::size_t b = 0; b < p.values.size(); ++b) {
      const auto& bd = plan.map.bindings[b];
      if (bd.thermal)
        therm[bd.path] = p.values[b];
      else
        mech.push_back({bd.path, p.values[b]});
    }
    mech.push_back({"seed", p.seed});
    const std::string key = mech.dump();
    auto [it, fresh] = group_of.emplace(key, int(plan.groups.size()));
    if (fresh) {
      GroupSpec g;
      g.id = it->second;
      g.scenario = plan.scenario;
      for (std::size_t b = 0; b < p.values.size(); ++b)
        if (!plan.map.bindings[b].thermal)
          set_dotted(g.scenario, plan.map.bindings[b].path, p.values[b]);
      set_dotted(g.scenario, plan.map.seed_path, p.seed);
      g.scenario_source = opt.scenario_path;
      g.h5_path = (fs::path(opt.out_dir) / (run_name(g.id) + ".h5")).string();
      plan.groups.push_back(std::move(g));
      lane_of.emplace_back();
      lane_sets.emplace_back();
    }
    const int gi = it->second;
    auto [lt, lfresh] =
        lane_of[std::size_t(gi)].emplace(therm.dump(), int(lane_sets[std::size_t(gi)].size()));
    if (lfresh) {
      char name[16];
      std::snprintf(name, sizeof name, "L%03d", lt->second);
      plan.groups[std::size_t(gi)].lane_names.push_back(name);
      lane_sets[std::size_t(gi)].push_back(therm);
    }
    PlannedRow row;
    row.design_cells = design.rows[p.row];
    row.seed = p.seed;
    row.replicate = p.replicate;
    row.group = gi;
    row.lane = lt->second;
    plan.rows.push_back(std::move(row));
  }
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    auto& spec = plan.groups[g];
    core::Json lanes = core::Json::array();
    for (std::size_t l = 0; l < spec.lane_names.size(); ++l)
      lanes.push_back({{"name", spec.lane_names[l]}, {"set", lane_sets[g][l]}});
    spec.scenario["heat"]["lanes"] = lanes;
    // The mechanics' own validation of every run's scenario, before anything runs.
    const Scenario sc = parse_scenario(spec.scenario, opt.scenario_path);
    for (double t : plan.map.times_s)
      if (t > sc.duration() + 1e-9)
        throw core::InputError("response time " + num_name(t) +
                                   " s is after the end of the protocol (" +
                                   num_name(sc.duration()) + " s)",
                               opt.map_path + ": times_s", "choose times within the protocol");
  }
  return plan;
}

std::string results_csv(const CampaignPlan& plan, const std::vector<GroupResult>& results) {
  core::CsvTable t;
  t.header = plan.design.header;
  t.header.push_back("bed_seed");
  for (const auto& c : plan.response_columns()) t.header.push_back(c);
  t.header.push_back("mechanical_run");
  for (const auto& row : plan.rows) {
    const GroupResult& g = results.at(std::size_t(row.group));
    const LaneSeries& l = g.lanes.at(std::size_t(row.lane));
    std::vector<std::string> cells = row.design_cells;
    cells.push_back(std::to_string(row.seed));
    const std::string what = run_name(row.group) + " lane " + l.name;
    for (double at : plan.map.times_s) cells.push_back(cell(value_at(l.time_s, l.bit_c, at, what)));
    for (double at : plan.map.times_s)
      cells.push_back(cell(value_at(l.time_s, l.sample_c, at, what)));
    cells.push_back(cell(l.sample_peak_c));
    cells.push_back(cell(l.ice_lost_kg));
    cells.push_back(cell(g.mean_torque_nm));
    cells.push_back(cell(l.frictional_heat_j));
    cells.push_back(cell(l.drive_work_j));
    cells.push_back(cell(l.torque_omega_work_j));
    cells.push_back(std::to_string(row.group));
    t.rows.push_back(std::move(cells));
  }
  return core::to_csv(t);
}

core::Json CampaignSummary::to_json() const {
  return {
      {"runs", runs},   {"runs_resumed", runs_resumed}, {"lanes", lanes},         {"rows", rows},
      {"ranks", ranks}, {"wall_time_s", wall_time_s},   {"results", results_path}};
}

namespace detail {

std::string run_name(int id) {
  char b[24];
  std::snprintf(b, sizeof b, "run-%03d", id);
  return b;
}

std::string result_to_journal(const GroupResult& r, int group) {
  return result_to_json(r, group).dump() + "\n";
}

bool result_from_journal(const std::string& text, const GroupSpec& g, GroupResult& out) {
  try {
    return parse_result(core::parse_json(text), g, out);
  } catch (const std::exception&) {
    return false;
  }
}

OutputFolder open_output(const CampaignOptions& opt, const CampaignPlan& plan) {
  OutputFolder o;
  o.dir = opt.out_dir;
  const fs::path& dir = o.dir;
  const fs::path manifest_path = dir / "campaign.json";
  const fs::path results_path = dir / "results.csv";
  std::error_code ec;
  const bool have_manifest = fs::exists(manifest_path, ec);
  if (have_manifest) {
    if (!opt.resume)
      throw core::InputError("folder " + dir.string() + " already holds a campaign",
                             manifest_path.string(),
                             "continue it with --resume, or choose another -o folder");
    const core::Json old = core::read_json_file(manifest_path.string());
    const core::Json now = plan.manifest();
    for (const char* key : {"scenario_fingerprint", "design_fingerprint", "map_fingerprint"}) {
      if (old.value(key, std::string()) != now[key].get<std::string>()) {
        const std::string what = std::string(key).substr(0, std::string(key).find('_'));
        throw core::InputError("--resume: " + dir.string() + " was made from another " + what +
                                   (what == "map" ? " (or --replicate-seeds)" : ""),
                               manifest_path.string(),
                               "resume with the same scenario, design, map and --replicate-seeds, "
                               "or choose another -o folder");
      }
    }
  } else if (fs::exists(results_path, ec)) {
    throw core::InputError("folder " + dir.string() + " holds a results.csv but no campaign.json",
                           results_path.string(), "choose another -o folder");
  }
  fs::create_directories(dir / "runs", ec);
  if (ec)
    throw core::InputError("cannot create " + (dir / "runs").string() + ": " + ec.message(), "-o",
                           "choose a writable folder");
  if (!have_manifest) core::write_file_atomic(manifest_path, plan.manifest().dump(2) + "\n");

  o.sum.runs = int(plan.groups.size());
  o.sum.rows = int(plan.rows.size());
  for (const auto& g : plan.groups) o.sum.lanes += int(g.lane_names.size());
  o.results.resize(plan.groups.size());
  o.done.assign(plan.groups.size(), false);
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    const fs::path journal = dir / "runs" / (run_name(int(g)) + ".json");
    if (fs::exists(plan.groups[g].h5_path, ec) &&
        load_result(journal, plan.groups[g], o.results[g])) {
      o.done[g] = true;
      ++o.sum.runs_resumed;
    }
  }
  if (opt.log && o.sum.runs_resumed > 0)
    opt.log("campaign: resuming, " + std::to_string(o.sum.runs_resumed) + " of " +
            std::to_string(o.sum.runs) + " runs already done");
  return o;
}

GroupResult run_group(GroupRunner& runner, const GroupSpec& spec, const fs::path& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  GroupResult r = runner.run(spec);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.lanes.size() != spec.lane_names.size())
    throw core::InternalError(run_name(spec.id) + ": the runner returned " +
                              std::to_string(r.lanes.size()) + " lanes, expected " +
                              std::to_string(spec.lane_names.size()));
  core::write_file_atomic(dir / "runs" / (run_name(spec.id) + ".json"),
                          result_to_journal(r, spec.id));
  return r;
}

std::string progress_line(int finished, int runs, const GroupSpec& spec, const GroupResult& r,
                          double eta_s, const std::string& where) {
  return "campaign: " + std::to_string(finished) + "/" + std::to_string(runs) + " runs done (" +
         run_name(spec.id) + where + ": " + std::to_string(spec.lane_names.size()) + " lanes, " +
         core::format_duration(r.wall_time_s) + "), ETA " + core::format_duration(eta_s);
}

void write_results(const CampaignOptions& opt, const CampaignPlan& plan, OutputFolder& o,
                   std::chrono::steady_clock::time_point start) {
  const fs::path results_path = o.dir / "results.csv";
  core::write_file_atomic(results_path, results_csv(plan, o.results));
  o.sum.results_path = results_path.string();
  o.sum.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (opt.log)
    opt.log("campaign: " + std::to_string(o.sum.rows) + " rows written to " + o.sum.results_path);
}

}  // namespace detail

CampaignSummary run_campaign(const CampaignOptions& opt, GroupRunner& runner) {
  const auto start = std::chrono::steady_clock::now();
  const CampaignPlan plan = plan_campaign(opt);
  detail::OutputFolder o = detail::open_output(opt, plan);
  int finished = o.sum.runs_resumed, ran = 0;
  double ran_time = 0.0;
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    if (o.done[g]) continue;
    const auto& spec = plan.groups[g];
    if (opt.log)
      opt.log("campaign: " + detail::run_name(spec.id) + " starting (" +
              std::to_string(spec.lane_names.size()) + " lanes)");
    o.results[g] = detail::run_group(runner, spec, o.dir);
    o.done[g] = true;
    ++finished;
    ++ran;
    ran_time += o.results[g].wall_time_s;
    if (opt.log)
      opt.log(detail::progress_line(finished, o.sum.runs, spec, o.results[g],
                                    ran_time / ran * (o.sum.runs - finished), ""));
  }
  detail::write_results(opt, plan, o, start);
  return o.sum;
}

}  // namespace icedrill::engine::campaign
