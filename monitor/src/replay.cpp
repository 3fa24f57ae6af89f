#include "mader_monitor/replay.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

namespace mader::monitor {

// Defined in the file generated from monitor/replay/replay.html.in (monitor/CMakeLists.txt).
extern const char* const kReplayTemplateText;

namespace {

constexpr const char* kDataPlaceholder = "__MADER_REPLAY_DATA__";
constexpr int kMinAheadPoints = 2, kMaxAheadPoints = 200;
constexpr long long kMinMaxPoints = 1000, kMaxMaxPoints = 100000000;

std::string num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// Sample times: t0 + k step while < t1, then t1 (a window of length 0 is {t0}).
std::vector<double> sampleTimes(double t0, double t1, double step) {
  std::vector<double> ts;
  for (long long k = 0;; ++k) {
    const double t = t0 + static_cast<double>(k) * step;
    if (!(t < t1 - 1e-9 * step)) break;
    ts.push_back(t);
  }
  ts.push_back(t1);
  return ts;
}

// n points evenly in time over [t, the trajectory's end]; one point (where it holds) when it has
// ended by t.
std::vector<Vec3> ahead(const PiecewisePolynomial& traj, double t, int n) {
  const double tm = traj.endTime();
  if (!(tm > t)) return {traj.position(t)};
  std::vector<Vec3> pts;
  pts.reserve(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double s = j == n - 1 ? tm : t + (tm - t) * static_cast<double>(j) / (n - 1);
    pts.push_back(traj.position(s));
  }
  return pts;
}

// (stamp, seq) order of trajectories, as the flown path's.
bool newer(double stamp_a, std::uint64_t seq_a, double stamp_b, std::uint64_t seq_b) {
  return std::tie(stamp_a, seq_a) > std::tie(stamp_b, seq_b);
}

double round4(double x) { return std::round(x * 1e4) / 1e4; }
double round6(double x) { return std::round(x * 1e6) / 1e6; }

nlohmann::json number(double x, double (*round)(double)) {
  return std::isfinite(x) ? nlohmann::json(round(x)) : nlohmann::json(nullptr);
}
nlohmann::json pos(const Vec3& v) {
  return {number(v.x(), round4), number(v.y(), round4), number(v.z(), round4)};
}
nlohmann::json exact(const Vec3& v) {  // sizes and scenario points, unrounded
  auto f = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {f(v.x()), f(v.y()), f(v.z())};
}
void appendFlat(nlohmann::json* a, const Vec3& v) {
  for (int k = 0; k < 3; ++k) a->push_back(number(v[k], round4));
}
nlohmann::json flat(const std::vector<Vec3>& pts) {
  nlohmann::json a = nlohmann::json::array();
  for (const Vec3& p : pts) appendFlat(&a, p);
  return a;
}
nlohmann::json ref(const ObjectRef& r) { return {{"kind", toString(r.kind)}, {"id", r.id}}; }
nlohmann::json mark(const ReplayMark& m) {
  return {{"a", ref(m.a)},
          {"b", ref(m.b)},
          {"time", number(m.time, round6)},
          {"start", number(m.start, round6)},
          {"end", number(m.end, round6)},
          {"ratio", std::isfinite(m.ratio) ? nlohmann::json(m.ratio) : nlohmann::json(nullptr)},
          {"pa", pos(m.pa)},
          {"pb", pos(m.pb)}};
}

}  // namespace

std::string ReplayOptions::validate() const {
  if (!(step >= kMinReplayStep && step <= kMaxReplayStep)) {
    return "step: " + num(step) + " s is outside [" + num(kMinReplayStep) + ", " +
           num(kMaxReplayStep) + "] s";
  }
  if (ahead_points < kMinAheadPoints || ahead_points > kMaxAheadPoints) {
    return "ahead_points: " + std::to_string(ahead_points) + " is outside [" +
           std::to_string(kMinAheadPoints) + ", " + std::to_string(kMaxAheadPoints) + "]";
  }
  if (max_points < kMinMaxPoints || max_points > kMaxMaxPoints) {
    return "max_points: " + std::to_string(max_points) + " is outside [" +
           std::to_string(kMinMaxPoints) + ", " + std::to_string(kMaxMaxPoints) + "]";
  }
  return "";
}

long long ReplayData::points() const {
  long long n = 0;
  for (const auto& a : agent_positions) n += static_cast<long long>(a.size());
  for (const auto& o : obstacle_positions) n += static_cast<long long>(o.size());
  for (const auto* set : {&committed_ahead, &candidate_ahead}) {
    for (const auto& a : *set) {
      for (const auto& s : a) n += static_cast<long long>(s.size());
    }
  }
  return n;
}

namespace {

// What the replay needs of the log; empty when it has it, else what is missing.
std::string checkLog(const RunLog& log) {
  if (!log.has_scenario) return "the log has no scenario record";
  const scenario::Scenario& sc = log.scenario;
  if (sc.agents.empty()) return "the log's scenario has no agents";
  if (log.agents.size() != sc.agents.size()) {
    return "the log holds " + std::to_string(log.agents.size()) + " flown paths for " +
           std::to_string(sc.agents.size()) + " agents";
  }
  return "";
}

// The window: the end record's, or [0, the last time] without one. Empty when it is finite
// and increasing, else what is wrong.
std::string setWindow(const RunLog& log, ReplayData* d) {
  d->has_end = log.has_end;
  if (log.has_end) {
    d->t_start = log.end.t_start;
    d->t_end = log.end.t;
  } else {
    d->t_start = 0.0;
    d->t_end = log.t_max;
  }
  if (!std::isfinite(d->t_start) || !std::isfinite(d->t_end) || d->t_end < d->t_start) {
    return "the window [" + num(d->t_start) + ", " + num(d->t_end) + "] s is not finite and " +
           "increasing" + (log.has_end ? "" : " (a log without an end record: [0, last time])");
  }
  return "";
}

// Robust mode (candidates logged, or an iteration that says so), and the sample times: the
// smallest multiple of the step whose samples fit in options.max_points. Empty when two
// samples fit, else why not.
std::string setSamples(const RunLog& log, const ReplayOptions& options, ReplayData* d) {
  const scenario::Scenario& sc = log.scenario;
  for (const TrajectoryRecord& r : log.trajectories) d->robust |= !r.committed;
  for (const StatsRecord& s : log.stats) d->robust |= s.mode == PlannerMode::kRobust;
  const long long n_agents = static_cast<long long>(sc.agents.size());
  const long long per_sample =
      n_agents * (1 + static_cast<long long>(options.ahead_points) * (d->robust ? 2 : 1)) +
      static_cast<long long>(sc.dynamic_obstacles.size());
  d->step_asked = options.step;
  d->ahead_points = options.ahead_points;
  // samples <= max_points / per_sample.
  if (per_sample * 2 > options.max_points) {
    return "options: max_points " + std::to_string(options.max_points) +
           " cannot hold two samples of " + std::to_string(per_sample) + " points";
  }
  const long long max_samples = options.max_points / per_sample;
  const double span = d->t_end - d->t_start;
  long long m =
      std::max(1LL, static_cast<long long>(std::floor(span / (options.step * (max_samples - 1)))));
  for (;; ++m) {
    d->step = options.step * static_cast<double>(m);
    d->times = sampleTimes(d->t_start, d->t_end, d->step);
    if (static_cast<long long>(d->times.size()) <= max_samples) break;
  }
  return "";
}

// Candidates per agent (by scenario index), by (stamp, seq).
std::vector<std::vector<const TrajectoryRecord*>> candidatesOf(
    const RunLog& log, const std::map<int, size_t>& agent_index) {
  std::vector<std::vector<const TrajectoryRecord*>> candidates(log.scenario.agents.size());
  for (const TrajectoryRecord& r : log.trajectories) {
    auto it = agent_index.find(r.id);
    if (r.committed || r.kind != TrajectoryKind::kAgent || it == agent_index.end()) continue;
    candidates[it->second].push_back(&r);
  }
  for (auto& c : candidates) {
    std::stable_sort(c.begin(), c.end(), [](const TrajectoryRecord* x, const TrajectoryRecord* y) {
      return newer(y->stamp, y->seq, x->stamp, x->seq);
    });
  }
  return candidates;
}

// Agent i at every sample time: where it is, what it committed to ahead, and (robust mode)
// the candidate it had not committed yet.
void sampleAgent(const RunLog& log, size_t i, const std::vector<const TrajectoryRecord*>& cs,
                 const ReplayOptions& options, ReplayData* d) {
  const FlownPath& path = log.agents[i];
  d->agent_positions[i].reserve(d->times.size());
  d->committed_ahead[i].reserve(d->times.size());
  size_t next_candidate = 0;  // cs[0, next_candidate) have stamp <= t
  for (const double t : d->times) {
    d->agent_positions[i].push_back(path.position(t));
    const CommittedTrajectory* active = path.activeAt(t);
    d->committed_ahead[i].push_back(
        active != nullptr ? ahead(active->traj, t, options.ahead_points) : std::vector<Vec3>{});
    if (!d->robust) continue;
    while (next_candidate < cs.size() && cs[next_candidate]->stamp <= t) ++next_candidate;
    const TrajectoryRecord* c = next_candidate > 0 ? cs[next_candidate - 1] : nullptr;
    const bool pending =
        c != nullptr && (active == nullptr || newer(c->stamp, c->seq, active->stamp,
                                                    static_cast<std::uint64_t>(active->seq)));
    d->candidate_ahead[i].push_back(pending ? ahead(c->traj, t, options.ahead_points)
                                            : std::vector<Vec3>{});
  }
}

void sampleMotion(const RunLog& log, const std::map<int, size_t>& agent_index,
                  const ReplayOptions& options, ReplayData* d) {
  const scenario::Scenario& sc = log.scenario;
  const auto candidates = candidatesOf(log, agent_index);
  d->agent_positions.assign(sc.agents.size(), {});
  d->committed_ahead.assign(sc.agents.size(), {});
  if (d->robust) d->candidate_ahead.assign(sc.agents.size(), {});
  for (size_t i = 0; i < sc.agents.size(); ++i) sampleAgent(log, i, candidates[i], options, d);
  d->obstacle_positions.assign(sc.dynamic_obstacles.size(), {});
  for (size_t o = 0; o < sc.dynamic_obstacles.size(); ++o) {
    d->obstacle_positions[o].reserve(d->times.size());
    for (const double t : d->times) {
      d->obstacle_positions[o].push_back(sc.dynamic_obstacles[o].model.position(t));
    }
  }
}

// Where an object of the run is at t (NaN for an object the run does not have).
class Locator {
 public:
  Locator(const RunLog& log, const std::map<int, size_t>& agent_index)
      : log_(log), agent_index_(agent_index) {
    for (const auto& o : log.scenario.dynamic_obstacles) dynamic_[o.id] = &o;
    for (const auto& o : log.scenario.static_obstacles) fixed_[o.id] = &o;
  }
  Vec3 operator()(const ObjectRef& r, double t) const {
    switch (r.kind) {
      case ObjectKind::kAgent: {
        auto it = agent_index_.find(r.id);
        if (it != agent_index_.end()) return log_.agents[it->second].position(t);
        break;
      }
      case ObjectKind::kDynamicObstacle:
        return obstacleAt(dynamic_, r.id, t);
      case ObjectKind::kStaticObstacle:
        return obstacleAt(fixed_, r.id, t);
    }
    return Vec3::Constant(kNaN);
  }

 private:
  using Obstacles = std::map<int, const scenario::ObstacleSpec*>;
  static Vec3 obstacleAt(const Obstacles& obstacles, int id, double t) {
    auto it = obstacles.find(id);
    return it != obstacles.end() ? it->second->model.position(t) : Vec3::Constant(kNaN);
  }
  const RunLog& log_;
  const std::map<int, size_t>& agent_index_;
  Obstacles dynamic_, fixed_;
};

// The marks: every collision event, and the closest approaches of the report.
void setMarks(const Locator& where, ReplayData* d) {
  for (const CollisionEvent& e : d->report.events) {
    ReplayMark k;
    k.a = e.a;
    k.b = e.b;
    k.start = e.start;
    k.end = e.end;
    k.ratio = e.min_ratio;
    k.time = std::isfinite(e.min_ratio_time) ? e.min_ratio_time : e.start;
    k.pa = where(k.a, k.time);
    k.pb = where(k.b, k.time);
    d->collisions.push_back(k);
  }
  auto closest = [&](const SafetyMin& s, bool* has, ReplayMark* k) {
    *has = std::isfinite(s.ratio) && std::isfinite(s.time);
    if (!*has) return;
    k->a = s.a;
    k->b = s.b;
    k->time = s.time;
    k->ratio = s.ratio;
    k->pa = where(s.a, s.time);
    k->pb = where(s.b, s.time);
  };
  closest(d->report.safety, &d->has_closest, &d->closest);
  closest(d->report.safety_agent_agent, &d->has_closest_agent_agent, &d->closest_agent_agent);
  closest(d->report.safety_agent_obstacle, &d->has_closest_agent_obstacle,
          &d->closest_agent_obstacle);
}

}  // namespace

ReplayData buildReplay(const RunLog& log, const ReplayOptions& options) {
  ReplayData d;
  auto fail = [&d](std::string e) {
    d.error = std::move(e);
    return d;
  };
  if (std::string e = options.validate(); !e.empty()) return fail("options: " + e);
  if (std::string e = checkLog(log); !e.empty()) return fail(e);
  const scenario::Scenario& sc = log.scenario;
  d.scenario = sc;
  if (std::string e = setWindow(log, &d); !e.empty()) return fail(e);
  if (std::string e = setSamples(log, options, &d); !e.empty()) return fail(e);
  MetricsOptions metrics_options;
  if (std::string e = deadWindowsOf(log, &metrics_options.dead); !e.empty()) {
    return fail("the kill and restart events: " + e);
  }
  d.report =
      computeMetrics(sc, log.agents, d.t_start, d.t_end, metrics_options, iterationStats(log));
  if (!d.report.ok()) return fail("metrics: " + d.report.error);
  std::map<int, size_t> agent_index;
  for (size_t i = 0; i < sc.agents.size(); ++i) agent_index[sc.agents[i].id] = i;
  sampleMotion(log, agent_index, options, &d);
  setMarks(Locator(log, agent_index), &d);
  return d;
}

nlohmann::json toJson(const ReplayData& d) {
  using nlohmann::json;
  const scenario::Scenario& sc = d.scenario;
  json agents = json::array(), statics = json::array(), dynamics = json::array();
  for (const auto& a : sc.agents) {
    agents.push_back({{"id", a.id},
                      {"start", exact(a.start)},
                      {"goal", exact(a.goal)},
                      {"half_extent", exact(a.half_extent)}});
  }
  for (const auto& o : sc.static_obstacles) {
    statics.push_back({{"id", o.id},
                       {"center", exact(o.model.position(0.0))},
                       {"half_extent", exact(o.model.half_extent)}});
  }
  for (const auto& o : sc.dynamic_obstacles) {
    dynamics.push_back({{"id", o.id}, {"half_extent", exact(o.model.half_extent)}});
  }
  json times = json::array();
  for (const double t : d.times) times.push_back(number(t, round6));
  json flown = json::array();
  for (size_t i = 0; i < d.agent_positions.size(); ++i) {
    json p = json::array(), ah = json::array(), cand = json::array();
    for (const Vec3& v : d.agent_positions[i]) appendFlat(&p, v);
    for (const auto& s : d.committed_ahead[i]) ah.push_back(flat(s));
    if (i < d.candidate_ahead.size()) {
      for (const auto& s : d.candidate_ahead[i]) cand.push_back(flat(s));
    }
    json a = {{"p", p}, {"ahead", ah}};
    if (d.robust) a["candidate"] = cand;
    flown.push_back(a);
  }
  json obst = json::array();
  for (const auto& o : d.obstacle_positions) {
    json p = json::array();
    for (const Vec3& v : o) appendFlat(&p, v);
    obst.push_back({{"p", p}});
  }
  json collisions = json::array();
  for (const ReplayMark& m : d.collisions) collisions.push_back(mark(m));
  auto maybe = [](bool has, const ReplayMark& m) { return has ? mark(m) : json(nullptr); };
  return {
      {"format", "mader-replay"},
      {"version", 1},
      {"scenario",
       {{"name", sc.name},
        {"seed", sc.seed},
        {"goal_radius", sc.goal_radius},
        {"workspace", {{"min", exact(sc.workspace.min)}, {"max", exact(sc.workspace.max)}}},
        {"agents", agents},
        {"static_obstacles", statics},
        {"dynamic_obstacles", dynamics}}},
      {"window",
       {{"t_start", d.t_start},
        {"t_end", d.t_end},
        {"has_end", d.has_end},
        {"step", d.step},
        {"step_asked", d.step_asked},
        {"samples", d.times.size()}}},
      {"robust", d.robust},
      {"ahead_points", d.ahead_points},
      {"times", times},
      {"agents", flown},
      {"obstacles", obst},
      {"marks",
       {{"collisions", collisions},
        {"closest", maybe(d.has_closest, d.closest)},
        {"closest_agent_agent", maybe(d.has_closest_agent_agent, d.closest_agent_agent)},
        {"closest_agent_obstacle", maybe(d.has_closest_agent_obstacle, d.closest_agent_obstacle)}}},
      {"report", toJson(d.report)}};
}

const std::string& replayTemplate() {
  static const std::string text(kReplayTemplateText);
  return text;
}

std::string renderReplayHtml(const nlohmann::json& data, std::string* error) {
  const std::string& tpl = replayTemplate();
  const size_t at = tpl.find(kDataPlaceholder);
  if (at == std::string::npos) {
    if (error != nullptr) *error = std::string("the page template has no ") + kDataPlaceholder;
    return "";
  }
  const std::string text = data.dump();
  std::string safe;
  safe.reserve(text.size() + text.size() / 64);
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      safe += "<\\/";
      ++i;
    } else {
      safe += text[i];
    }
  }
  if (error != nullptr) error->clear();
  return tpl.substr(0, at) + safe + tpl.substr(at + std::string(kDataPlaceholder).size());
}

}  // namespace mader::monitor
