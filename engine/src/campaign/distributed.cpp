// The campaign over MPI ranks. Protocol (all point to point, on MPI_COMM_WORLD):
//   rank 0 -> each rank  kPlan    {"ok": false, "code"} (bad input: stop now), or
//                                  {"ok": true, "out_dir", "groups": [this rank's specs]}
//   rank r -> rank 0     kResult  a finished run's journal text (as in DIR/runs/run-NNN.json)
//                        kError   {"code", "message"}: a run failed; rank r starts no more
//                        kDone    rank r has nothing more to send
//   rank 0 -> rank r     kStop    start no more runs (another rank failed)
//                        kFinal   the job's exit code; sent last, after every kDone
// Each rank runs its mechanical runs on a second thread while its main thread (the only one
// that calls MPI: MPI_THREAD_FUNNELED) polls with MPI_Iprobe/MPI_Test and short sleeps. No
// rank ever blocks inside MPI waiting for another's run, so a waiting rank does not spin a
// core (Open MPI's blocking calls busy-poll) and rank 0 reports progress as runs finish.
#include "icedrill/engine/campaign/distributed.h"

#include <chrono>
#include <cstdlib>
#include <deque>
#include <exception>
#include <future>
#include <iostream>
#include <list>
#include <optional>
#include <string>
#include <thread>

#include "campaign_internal.h"
#include "icedrill/core/error.h"
#include "icedrill/core/json_io.h"

#ifdef ICEDRILL_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no deprecated C++ bindings
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace icedrill::engine::campaign {
namespace {

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end && *end == '\0' && x >= 0 && x < 1000000) ? int(x) : -1;
}

}  // namespace

LaunchInfo launch_info_from_env() {
  const char* names[][2] = {{"OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK"},
                            {"PMI_SIZE", "PMI_RANK"}};
  for (const auto& n : names) {
    const int size = env_int(n[0]), rank = env_int(n[1]);
    if (size >= 1 && rank >= 0 && rank < size) return {rank, size};
  }
  return {};
}

bool built_with_mpi() {
#ifdef ICEDRILL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

void check_launch(const LaunchInfo& info, bool have_mpi) {
  if (info.size <= 1 || have_mpi) return;
  throw core::InputError(
      "icedrill was started as " + std::to_string(info.size) +
          " MPI ranks but was built without MPI, so every rank would run the whole campaign "
          "into the same folder",
      "mpirun -np " + std::to_string(info.size),
      "run it as one process (without mpirun), or install Open MPI (libopenmpi-dev) and "
      "rebuild so that CMake finds MPI");
}

CampaignSummary run_campaign_launched(const CampaignOptions& opt, GroupRunner& runner) {
  const LaunchInfo info = launch_info_from_env();
  if (info.size <= 1) return run_campaign(opt, runner);
  if (!built_with_mpi()) {
    if (info.rank != 0) {
      // Rank 0 reports the refusal; the copies say nothing and write nothing.
      CampaignSummary quiet;
      quiet.root = false;
      quiet.ranks = info.size;
      return quiet;
    }
    check_launch(info, false);
  }
  return run_campaign_mpi(opt, runner);
}

#ifndef ICEDRILL_HAVE_MPI

CampaignSummary run_campaign_mpi(const CampaignOptions&, GroupRunner&) {
  throw core::InputError("this icedrill was built without MPI", "icedrill campaign under mpirun",
                         "install Open MPI (libopenmpi-dev) and rebuild, or run one process");
}

#else

namespace {

enum Tag : int { kPlan = 101, kResult, kError, kDone, kStop, kFinal };
constexpr auto kPoll = std::chrono::milliseconds(5);

// MPI for the duration of one campaign.
class MpiSession {
 public:
  MpiSession() {
    int initialised = 0, finalised = 0;
    MPI_Initialized(&initialised);
    MPI_Finalized(&finalised);
    if (initialised || finalised)
      throw core::InternalError("MPI was already initialised in this process");
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (provided < MPI_THREAD_FUNNELED) {
      // The runs use OpenMP threads and a compute thread; MPI must tolerate them.
      if (rank_ == 0)
        std::cerr << "icedrill: error: internal failure: the MPI library does not provide "
                     "MPI_THREAD_FUNNELED, run the campaign as one process\n";
      MPI_Abort(MPI_COMM_WORLD, core::kExitInternal);
    }
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// Non-blocking sends whose buffers live until MPI is done with them.
class Outbox {
 public:
  void send(int dest, int tag, std::string text) {
    items_.push_back({std::move(text), MPI_REQUEST_NULL});
    auto& it = items_.back();
    MPI_Isend(it.text.data(), int(it.text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD,
              &it.request);
  }
  void progress() {
    for (auto it = items_.begin(); it != items_.end();) {
      int flag = 0;
      MPI_Test(&it->request, &flag, MPI_STATUS_IGNORE);
      it = flag ? items_.erase(it) : std::next(it);
    }
  }
  void drain() {
    for (progress(); !items_.empty(); progress()) std::this_thread::sleep_for(kPoll);
  }

 private:
  struct Item {
    std::string text;
    MPI_Request request;
  };
  std::list<Item> items_;  // a list: an element's buffer never moves
};

struct Message {
  int source = 0, tag = 0;
  std::string text;
};

std::optional<Message> try_receive(int source, int tag) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return std::nullopt;
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  Message m{st.MPI_SOURCE, st.MPI_TAG, std::string(std::size_t(n), '\0')};
  MPI_Recv(m.text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return m;
}

Message receive(int source, int tag, Outbox& out) {
  for (;;) {
    if (auto m = try_receive(source, tag)) return *m;
    out.progress();
    std::this_thread::sleep_for(kPoll);
  }
}

core::Json spec_to_json(const GroupSpec& g) {
  return {{"id", g.id},
          {"scenario", g.scenario},
          {"lane_names", g.lane_names},
          {"scenario_source", g.scenario_source},
          {"h5_path", g.h5_path}};
}

GroupSpec spec_from_json(const core::Json& j) {
  GroupSpec g;
  g.id = j.at("id").get<int>();
  g.scenario = j.at("scenario");
  g.lane_names = j.at("lane_names").get<std::vector<std::string>>();
  g.scenario_source = j.at("scenario_source").get<std::string>();
  g.h5_path = j.at("h5_path").get<std::string>();
  return g;
}

// The exit code and the one-line message of an error, as main() would print them.
std::pair<int, std::string> describe(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const core::Error& x) {
    return {x.exit_code(), x.what()};
  } catch (const std::bad_alloc&) {
    return {core::kExitInternal, "out of memory, reduce the problem size"};
  } catch (const std::exception& x) {
    return {core::kExitInternal, std::string("internal failure: ") + x.what() +
                                     ", please report it with the command that caused it"};
  } catch (...) {
    return {core::kExitInternal, "internal failure: unknown exception"};
  }
}

// One mechanical run at a time on a second thread, so the main thread stays free for MPI.
class ComputeThread {
 public:
  bool busy() const { return busy_; }
  void start(GroupRunner& runner, const GroupSpec& spec, const std::filesystem::path& dir) {
    future_ = std::async(std::launch::async,
                         [&runner, &spec, dir] { return detail::run_group(runner, spec, dir); });
    busy_ = true;
  }
  bool ready() const {
    return busy_ && future_.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  }
  GroupResult take() {  // rethrows the run's exception
    busy_ = false;
    return future_.get();
  }

 private:
  std::future<GroupResult> future_;
  bool busy_ = false;
};

// Rank 0. An error handled through the protocol (every rank told, nothing left waiting) comes
// back in `failure`; anything thrown is unexpected.
CampaignSummary run_root(const CampaignOptions& opt, GroupRunner& runner, int size,
                         std::exception_ptr& failure) {
  const auto start = std::chrono::steady_clock::now();
  Outbox out;
  std::optional<CampaignPlan> plan;
  detail::OutputFolder o;
  try {
    plan = plan_campaign(opt);
    o = detail::open_output(opt, *plan);
  } catch (...) {
    failure = std::current_exception();
  }
  if (failure) {
    // Bad input (or an unwritable folder): nothing ran, nothing is distributed.
    const std::string stop = core::Json{{"ok", false}, {"code", describe(failure).first}}.dump();
    for (int r = 1; r < size; ++r) out.send(r, kPlan, stop);
    out.drain();
    return {};
  }

  // The runs still to do, round-robin: the k-th goes to rank k mod size.
  std::vector<std::vector<int>> share(static_cast<std::size_t>(size));
  int k = 0;
  for (std::size_t g = 0; g < plan->groups.size(); ++g)
    if (!o.done[g]) share[std::size_t(k++ % size)].push_back(int(g));
  for (int r = 1; r < size; ++r) {
    core::Json groups = core::Json::array();
    for (int g : share[std::size_t(r)])
      groups.push_back(spec_to_json(plan->groups[std::size_t(g)]));
    out.send(r, kPlan,
             core::Json{{"ok", true}, {"out_dir", o.dir.string()}, {"groups", groups}}.dump());
  }
  if (opt.log)
    opt.log("campaign: " + std::to_string(k) + " of " + std::to_string(o.sum.runs) +
            " runs to do over " + std::to_string(size) + " MPI ranks");

  std::deque<int> mine(share[0].begin(), share[0].end());
  std::vector<bool> open(std::size_t(size), true);
  int open_ranks = size - 1, finished = o.sum.runs_resumed, ran = 0, current = -1;
  double ran_time = 0.0;
  bool stopping = false;
  const auto stop_all = [&] {
    if (stopping) return;
    stopping = true;
    for (int r = 1; r < size; ++r)
      if (open[std::size_t(r)]) out.send(r, kStop, "");
  };
  const auto record = [&](int g, GroupResult r, int rank) {
    const auto& spec = plan->groups[std::size_t(g)];
    ++finished;
    ++ran;
    ran_time += r.wall_time_s;
    if (opt.log) {
      // Mean run time × runs left, shared by the ranks.
      const double eta = ran_time / ran * (o.sum.runs - finished) / size;
      opt.log(detail::progress_line(finished, o.sum.runs, spec, r, eta,
                                    " on rank " + std::to_string(rank)));
    }
    o.results[std::size_t(g)] = std::move(r);
    o.done[std::size_t(g)] = true;
  };

  ComputeThread compute;
  for (;;) {
    bool idle = true;
    if (!compute.busy() && !stopping && !mine.empty()) {
      current = mine.front();
      mine.pop_front();
      const auto& spec = plan->groups[std::size_t(current)];
      if (opt.log)
        opt.log("campaign: " + detail::run_name(spec.id) + " starting on rank 0 (" +
                std::to_string(spec.lane_names.size()) + " lanes)");
      compute.start(runner, spec, o.dir);
      idle = false;
    }
    if (compute.ready()) {
      idle = false;
      try {
        record(current, compute.take(), 0);
      } catch (...) {
        if (!failure) failure = std::current_exception();
        stop_all();
      }
    }
    while (auto m = try_receive(MPI_ANY_SOURCE, MPI_ANY_TAG)) {
      idle = false;
      if (m->tag == kResult) {
        const int g = core::parse_json(m->text).at("group").get<int>();
        GroupResult r;
        if (g < 0 || g >= int(plan->groups.size()) ||
            !detail::result_from_journal(m->text, plan->groups[std::size_t(g)], r))
          throw core::InternalError("rank " + std::to_string(m->source) +
                                    " sent a result that matches no run");
        record(g, std::move(r), m->source);
      } else if (m->tag == kError) {
        const core::Json e = core::parse_json(m->text);
        if (!failure)
          failure = std::make_exception_ptr(
              core::Error(e.at("message").get<std::string>() + " (MPI rank " +
                              std::to_string(m->source) + " of " + std::to_string(size) + ")",
                          e.at("code").get<int>()));
        stop_all();
      } else if (m->tag == kDone) {
        open[std::size_t(m->source)] = false;
        --open_ranks;
      }
    }
    out.progress();
    if (!compute.busy() && (mine.empty() || stopping) && open_ranks == 0) break;
    if (idle) std::this_thread::sleep_for(kPoll);
  }

  if (!failure) {
    try {
      detail::write_results(opt, *plan, o, start);
    } catch (...) {
      failure = std::current_exception();
    }
  }
  const int code = failure ? describe(failure).first : core::kExitOk;
  for (int r = 1; r < size; ++r) out.send(r, kFinal, std::to_string(code));
  out.drain();
  if (failure) {
    if (opt.log && o.sum.runs > 0)
      opt.log("campaign: stopped; " + std::to_string(finished) + " of " +
              std::to_string(o.sum.runs) + " runs are journalled, --resume continues");
    return {};
  }
  o.sum.ranks = size;
  return o.sum;
}

CampaignSummary run_rank(GroupRunner& runner, int size) {
  CampaignSummary quiet;
  quiet.root = false;
  quiet.ranks = size;
  Outbox out;
  const core::Json plan = core::parse_json(receive(0, kPlan, out).text);
  if (!plan.at("ok").get<bool>()) return quiet;  // rank 0 reports the bad input
  const std::filesystem::path dir = plan.at("out_dir").get<std::string>();
  std::vector<GroupSpec> specs;
  for (const auto& j : plan.at("groups")) specs.push_back(spec_from_json(j));

  std::size_t next = 0;
  bool stopping = false;
  ComputeThread compute;
  const GroupSpec* current = nullptr;
  for (;;) {
    bool idle = true;
    if (!compute.busy() && !stopping && next < specs.size()) {
      current = &specs[next++];
      compute.start(runner, *current, dir);
      idle = false;
    }
    if (compute.ready()) {
      idle = false;
      try {
        out.send(0, kResult, detail::result_to_journal(compute.take(), current->id));
      } catch (...) {
        const auto [code, message] = describe(std::current_exception());
        out.send(0, kError, core::Json{{"code", code}, {"message", message}}.dump());
        stopping = true;
      }
    }
    if (try_receive(0, kStop)) stopping = true;
    out.progress();
    if (!compute.busy() && (stopping || next == specs.size())) break;
    if (idle) std::this_thread::sleep_for(kPoll);
  }
  out.send(0, kDone, "");
  for (;;) {  // until kFinal; a kStop that crossed our kDone is simply dropped
    const Message m = receive(0, MPI_ANY_TAG, out);
    if (m.tag == kFinal) break;
  }
  out.drain();
  return quiet;
}

}  // namespace

CampaignSummary run_campaign_mpi(const CampaignOptions& opt, GroupRunner& runner) {
  MpiSession mpi;
  if (mpi.size() == 1) return run_campaign(opt, runner);
  // Anything thrown outside the protocol's own error paths would leave the other ranks
  // waiting: abort the whole job instead (finished runs stay journalled for --resume).
  std::exception_ptr failure;
  CampaignSummary sum;
  try {
    sum =
        mpi.rank() == 0 ? run_root(opt, runner, mpi.size(), failure) : run_rank(runner, mpi.size());
  } catch (...) {
    const auto [code, message] = describe(std::current_exception());
    std::cerr << "icedrill: error: " << message << " (MPI rank " << mpi.rank() << ")\n";
    MPI_Abort(MPI_COMM_WORLD, code);
  }
  if (failure) std::rethrow_exception(failure);  // rank 0 only; MPI is finalised on the way
  return sum;
}

#endif

}  // namespace icedrill::engine::campaign
