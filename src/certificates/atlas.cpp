#include "ovm/certificates/atlas.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "ovm/build_info.hpp"
#include "ovm/certificates/atlas_check.hpp"
#include "ovm/certificates/barrier.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/certificates/flow_lemmas.hpp"
#include "ovm/io/progress.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/prover.hpp"
#include "ovm/provers/region.hpp"

namespace ovm::atlas {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

Interval Params<Interval>::*const kFields[6] = {&Params<Interval>::alpha, &Params<Interval>::beta,
                                                &Params<Interval>::d,     &Params<Interval>::v0,
                                                &Params<Interval>::x0,    &Params<Interval>::y0};

double parse_hex(const nlohmann::json& j) {
  if (!j.is_string()) throw std::invalid_argument("expected a hexadecimal double, got " + j.dump());
  const std::string s = j.get<std::string>();
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(x)) {
    throw std::invalid_argument("not a finite hexadecimal double: \"" + s + "\"");
  }
  return x;
}

nlohmann::json claim_json(const Claim& c, const std::string& part) {
  nlohmann::json j = {{"id", c.id}, {"part", part}, {"verdict", to_string(c.verdict)}};
  j["margin"] = c.margin ? interval_json(*c.margin) : nlohmann::json();
  if (!c.witness.is_null()) j["witness"] = c.witness;
  return j;
}

// E:digammaclaim on a piece: sup digamma over the danger region by branch and bound with a
// budget of boxes (the top of the queue bounds the sup whenever the budget runs out). Where
// it is proved, the cover the search ended with goes with it (extra "cover"), so that
// check-atlas re-verifies the bound leaf by leaf instead of searching again.
Certificate region_certificate(const Region2dMaximum& m) {
  Certificate c;
  c.proof = "region";
  Claim cl;
  cl.id = "E:digammaclaim";
  cl.statement = "digamma <= 0 on the danger region";
  cl.verdict = verdict_le(m.value, Interval(0.0));
  cl.margin = -m.value;
  if (cl.verdict == Verdict::refuted) cl.witness = {{"x", m.argmax_x}, {"y", m.argmax_y}};
  c.claims.push_back(cl);
  c.constants.push_back({"digamma_max", m.value, "sup digamma over the danger region"});
  return c;
}

// Where the search leaves it undecided (a wide piece), the bound without search of
// structural_digamma_max (region.hpp), whose record has no cover: check-atlas re-runs it.
Certificate region_part(const Box& b, const Options& o) {
  DigammaCover cover;
  std::optional<Certificate> c;
  try {
    c = region_certificate(certify_digamma_max(params_of(b), o.region_boxes, 0, &cover));
    if (c->claims.front().verdict == Verdict::proved) c->extra["cover"] = cover_json(cover);
    if (c->claims.front().verdict != Verdict::inconclusive) return *c;
  } catch (const DomainError&) {  // an enclosure too wide for the search's formulas
  }
  Certificate s = region_certificate(structural_digamma_max(params_of(b)));
  return s.claims.front().verdict == Verdict::proved || !c ? s : *c;
}

bool all_proved(const FlowLemmas& l) {
  return l.upperinvariant.verdict == Verdict::proved && l.yinc.verdict == Verdict::proved &&
         l.xi_prime.verdict == Verdict::proved;
}

// The flow lemmas that are parameter statements (flow_lemmas.hpp); the trajectory claims of
// the flow part are about one initial point each, not the atlas's business. Where they are not
// all proved on a piece wide in d, they are taken from the piece's image under the d-scaling
// (reduce_d), which contains the images of all its parameters: they are sign statements that
// the scaling keeps (dy/dt and xi' are multiplied by d, x_-/2 divided by it: test_atlas), so
// the image's proofs are the piece's, with the margins divided by d. (Over a wide d the
// model's V(x/d) at x = x_-/2 loses the tie between x_- and d that the image has built in.)
Certificate flow_part(const Box& b) {
  FlowLemmas l = flow_parameter_lemmas(params_of(b));
  if (!all_proved(l) && !b[2].is_point()) {
    FlowLemmas r = flow_parameter_lemmas(params_of(reduce_d(b)));
    if (all_proved(r)) {
      for (Claim* c : {&r.upperinvariant, &r.yinc, &r.xi_prime}) {
        if (c->margin) c->margin = *c->margin / b[2];
      }
      r.m_upper = r.m_upper / b[2];
      l = r;
    }
  }
  Certificate c;
  c.proof = "flow";
  c.claims = {l.upperinvariant, l.yinc, l.xi_prime};
  c.constants.push_back(
      {"upperinvariant_margin", l.m_upper, "inf of dy/dt on (0, x_-/2) x {0} (L:upperinvariant)"});
  return c;
}

// The factor of eps^2 L in P:longcollision's bound, 4 (C1 + C2) / phi_lower^2 with C1 =
// x_dagger K_phi_2 and C2 = K_phi_1^2 (stochastic.cpp), from the barrier part's enclosures of
// K_phi_1 and K_phi_2 (sup |phi'|, sup |phi''|) and the model's x_dagger and phi_lower.
std::optional<Interval> longcollision_factor(const Box& b, const Certificate& barrier) {
  const Constant* k1 = barrier.constant("K_phi_1");
  const Constant* k2 = barrier.constant("K_phi_2");
  if (k1 == nullptr || k2 == nullptr) return std::nullopt;
  const Params<Interval> p = params_of(b);
  return 4.0 * (x_dagger(p) * k2->value + sqr(k1->value)) / sqr(phi_lower(p));
}

}  // namespace

Box box_of(const Params<Interval>& p) {
  Box b;
  for (int i = 0; i < 6; ++i) b[i] = p.*kFields[i];
  return b;
}

Params<Interval> params_of(const Box& b) {
  return make_params(b[0], b[1], b[2], b[3], b[4], b[5]);
}

std::string exact_decimal(double x) {
  // A double has at most 767 significant decimal digits; glibc prints them exactly.
  std::vector<char> buf(1100);
  std::snprintf(buf.data(), buf.size(), "%.767e", x);
  std::string s(buf.data());
  const std::size_t e = s.find('e');
  std::string mant = s.substr(0, e);
  const std::string expo = s.substr(e);
  while (!mant.empty() && mant.back() == '0') mant.pop_back();
  if (!mant.empty() && mant.back() == '.') mant.pop_back();
  return mant + expo;
}

Scenario scenario_of(const Box& b, const std::string& name) {
  Scenario s;
  s.name = name;
  ParamText* fields[] = {&s.alpha, &s.beta, &s.d, &s.v0, &s.x0, &s.y0};
  for (int i = 0; i < 6; ++i) {
    fields[i]->lo = exact_decimal(b[i].lo());
    fields[i]->hi = b[i].is_point() ? fields[i]->lo : exact_decimal(b[i].hi());
  }
  s.raw = s.to_json();
  return s;
}

nlohmann::json box_json(const Box& b) {
  nlohmann::json j = nlohmann::json::array();
  for (const Interval& x : b) j.push_back({hex(x.lo()), hex(x.hi())});
  return j;
}

Box box_from_json(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 6) throw std::invalid_argument("a box is 6 [lo, hi] pairs");
  Box b;
  for (int i = 0; i < 6; ++i) {
    if (!j[i].is_array() || j[i].size() != 2) {
      throw std::invalid_argument("a box is 6 [lo, hi] pairs");
    }
    const double lo = parse_hex(j[i][0]), hi = parse_hex(j[i][1]);
    if (!(lo <= hi)) throw std::invalid_argument("a box side has lo > hi");
    b[i] = Interval(lo, hi);
  }
  return b;
}

Box reduce_d(const Box& b) {
  Box r = b;
  r[0] = b[0] * b[2];
  r[1] = b[1] / b[2];
  r[2] = Interval(1.0);
  r[4] = b[4] / b[2];
  return r;
}

const std::vector<std::string>& part_names() {
  static const std::vector<std::string> names = {"constants", "barrier", "region", "flow"};
  return names;
}

std::vector<std::pair<std::string, std::string>> atlas_claim_keys(const nlohmann::json& nodes) {
  static const std::vector<std::pair<std::string, std::string>> fixed = {
      {"constants", "E:equil"},
      {"constants", "R:Pstructure"},
      {"constants", "E:xbar"},
      {"constants", "P:explicitformula"},
      {"constants", "E:levelsetscompact"},
      {"constants", "E:fbound"},
      {"constants", "E:fprimebound"},
      {"barrier", "E:stochasticbarrier"},
      {"barrier", "L:stochasticbarrier"},
      {"barrier", "E:philowerbound"},
      {"barrier", "E:lowerbarrier"},
      {"barrier", "E:barrierbounds"},
      {"barrier", "L:phiprops"},
      {"barrier", "E:phibarder"},
      {"barrier", "E:phibds"},
      {"region", "E:digammaclaim"},
      {"flow", "L:upperinvariant"},
      {"flow", "L:yinc"},
      {"flow", "L:collision_avoid/xi_prime"}};
  std::vector<std::pair<std::string, std::string>> keys = fixed;
  for (const std::string& part : part_names()) {
    for (const auto& n : nodes) {
      if (!n.contains("result")) continue;
      const nlohmann::json& r = n.at("result");
      if (r.is_null() || !r.at("parts").contains(part)) continue;
      for (const auto& cl : r["parts"][part]["claims"]) {
        const std::pair<std::string, std::string> k{part, cl.at("id").get<std::string>()};
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
      }
    }
  }
  return keys;
}

nlohmann::json Options::to_json() const {
  return {{"max_depth", max_depth},
          {"min_depth", min_depth},
          {"max_pieces", max_pieces},
          {"region_boxes", region_boxes},
          {"reduce_d", reduce_d}};
}

namespace {

// The "longcollision" part on a piece: the factor from the piece's own barrier certificate
// (`barrier`, computed here unless this evaluation ran the barrier part already).
Certificate factor_part_on(const Box& b, const Scenario& s, std::optional<Certificate>& barrier) {
  if (!barrier) barrier = certify_barrier(s);
  Certificate c;
  c.proof = factor_part();
  if (const auto f = longcollision_factor(b, *barrier)) {
    c.constants.push_back({"longcollision_factor", *f, ""});
  }
  return c;
}

Certificate part_on(const std::string& part, const Box& b, const Scenario& s, const Options& o,
                    std::optional<Certificate>& barrier) {
  if (part == factor_part()) return factor_part_on(b, s, barrier);
  if (part == "barrier") {
    barrier = certify_barrier(s);
    return *barrier;
  }
  return part == "constants" ? certify_constants(s)
         : part == "region"  ? region_part(b, o)
                             : flow_part(b);
}

nlohmann::json part_json(const Certificate& c, const std::string& part) {
  nlohmann::json r = {{"claims", nlohmann::json::array()}, {"constants", nlohmann::json::object()}};
  for (const Claim& cl : c.claims) r["claims"].push_back(claim_json(cl, part));
  for (const Constant& k : c.constants) r["constants"][k.name] = interval_json(k.value);
  if (c.extra.contains("cover")) r["cover"] = c.extra["cover"];
  return r;
}

}  // namespace

nlohmann::json proved_region_record(const Interval& digamma_max, const nlohmann::json& cover) {
  Region2dMaximum m;
  m.value = digamma_max;
  Certificate c = region_certificate(m);
  if (c.claims.front().verdict != Verdict::proved) return nullptr;
  c.extra["cover"] = cover;
  return part_json(c, "region");
}

const std::string& factor_part() {
  static const std::string name = "longcollision";
  return name;
}

nlohmann::json evaluate_piece(const Box& b, const std::vector<std::string>& parts,
                              const Options& o) {
  const auto start = Clock::now();
  const Scenario s = scenario_of(b, "piece");
  nlohmann::json out = nlohmann::json::object();
  std::optional<Certificate> barrier;
  auto run = [&](const std::string& part) {
    try {
      out[part] = part_json(part_on(part, b, s, o, barrier), part);
    } catch (const std::exception& e) {
      // A domain error (an enclosure too wide for a formula) leaves the part undecided here.
      out[part] = {{"claims", nlohmann::json::array()},
                   {"constants", nlohmann::json::object()},
                   {"error", e.what()}};
    }
  };
  for (const std::string& part : parts) run(part);
  // The factor comes free with a barrier certificate of the piece.
  if (barrier && !out.contains(factor_part())) run(factor_part());
  return {{"parts", out}, {"seconds", since(start)}};
}

std::string task_string(const std::string& path, const Box& b,
                        const std::vector<std::string>& parts, const Options& o) {
  return nlohmann::json{
      {"path", path}, {"box", box_json(b)}, {"parts", parts}, {"region_boxes", o.region_boxes}}
      .dump();
}

std::string evaluate_task(const std::string& task) {
  const nlohmann::json t = nlohmann::json::parse(task);
  Options o;
  o.region_boxes = t.at("region_boxes").get<long>();
  const nlohmann::json r =
      evaluate_piece(box_from_json(t.at("box")), t.at("parts").get<std::vector<std::string>>(), o);
  return nlohmann::json{{"path", t.at("path")}, {"result", r}}.dump();
}

// ---- the tree ---------------------------------------------------------------------------

namespace {

std::string parent_of(const std::string& path) {
  return path.substr(0, path.size() - 1);
}

// Per part of node `path`: "proved" (every claim, here or at an ancestor), "refuted", or
// "open"; and the parts its children must run. A node's own evaluation of a part (every part
// down to --min-depth) decides for it, as it does for check-atlas.
std::map<std::string, std::string> part_states(const Atlas& a, const std::string& path) {
  std::map<std::string, std::string> st;
  if (!path.empty()) st = part_states(a, parent_of(path));
  const Node& n = a.nodes.at(path);
  if (!n.result) return st;
  for (const std::string& part : part_names()) {
    const nlohmann::json& parts = (*n.result)["parts"];
    if (!parts.contains(part)) continue;
    const nlohmann::json& r = parts[part];
    std::string s = r.contains("error") ? "open" : "proved";
    for (const auto& c : r["claims"]) {
      const std::string v = c["verdict"].get<std::string>();
      if (v == "refuted") s = "refuted";
      if (v != "proved" && s == "proved") s = "open";
    }
    st[part] = s;
  }
  return st;
}

}  // namespace

std::pair<Box, Box> split_box(const Box& b, int k, double m) {
  Box l = b, r = b;
  l[k] = Interval(b[k].lo(), m);
  r[k] = Interval(m, b[k].hi());
  return {l, r};
}

int split_choice(const Box& root, const Box& b, double* at) {
  int best = -1;
  double best_rel = 0;
  for (int k = 0; k < 6; ++k) {
    if (root[k].is_point()) continue;
    const double m = b[k].lo() + (b[k].hi() - b[k].lo()) / 2;
    if (!(m > b[k].lo() && m < b[k].hi())) continue;
    const double rel = (b[k].hi() - b[k].lo()) / (root[k].hi() - root[k].lo());
    if (rel > best_rel) {
      best_rel = rel;
      best = k;
      *at = m;
    }
  }
  return best;
}

std::string fate(const Atlas& a, const std::string& path) {
  const Node& n = a.nodes.at(path);
  if (!n.result) return "pending";
  const auto st = part_states(a, path);
  bool all = true;
  for (const std::string& part : part_names()) {
    const auto it = st.find(part);
    if (it == st.end()) return "inconclusive";  // a part no evaluation covers
    if (it->second == "refuted") return "refuted";
    all = all && it->second == "proved";
  }
  double at = 0;
  const int depth = static_cast<int>(path.size());
  const bool splittable = depth < a.options.max_depth && split_choice(a.root, n.box, &at) >= 0;
  if (all && !(depth < a.options.min_depth && splittable)) return "proved";
  if (splittable) return "split";
  return "inconclusive";
}

namespace {

// The parts not proved on node `path` nor on an ancestor: those its children run.
std::vector<std::string> open_parts(const Atlas& a, const std::string& path) {
  const auto st = part_states(a, path);
  std::vector<std::string> out;
  for (const std::string& part : part_names()) {
    const auto it = st.find(part);
    if (it == st.end() || it->second != "proved") out.push_back(part);
  }
  return out;
}

// Down to --min-depth every part; below, the parts still open.
std::vector<std::string> parts_to_run(const Atlas& a, const std::string& path) {
  if (static_cast<int>(path.size()) <= a.options.min_depth) return part_names();
  return open_parts(a, parent_of(path));
}

nlohmann::json checkpoint_key(const Atlas& a) {
  return {{"root", box_json(a.root)},       {"region_boxes", a.options.region_boxes},
          {"reduce_d", a.options.reduce_d}, {"min_depth", a.options.min_depth},
          {"samples", a.options.samples},   {"git", build_info::git}};
}

struct Task {
  std::string path;
  Box box;
  std::vector<std::string> parts;
};

// Evaluates the tasks on the local threads and the remote workers; `done` runs on the calling
// thread for each result. Stops handing out tasks when `stop` says so, and waits for those
// under way.
class Dispatcher {
 public:
  using Done = std::function<void(std::size_t, nlohmann::json)>;
  Dispatcher(const Options& o, const RunControl& c) : o_(o), c_(c) {}

  void run(const std::vector<Task>& tasks, const Done& done, const std::function<bool()>& stop) {
    tasks_ = &tasks;
    next_ = finished_ = in_flight_ = 0;
    stopping_ = false;
    busy_.clear();
    index_.clear();
    for (std::size_t i = 0; i < tasks.size(); ++i) index_[tasks[i].path] = i;
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, o_.threads); ++t) pool.emplace_back([this] { work(); });
    for (bool more = true; more;) {
      std::vector<std::pair<std::size_t, nlohmann::json>> got = take(stop);
      poll_remote(got);
      for (auto& [i, r] : got) done(i, std::move(r));
      std::lock_guard<std::mutex> lk(m_);
      in_flight_ -= got.size();
      finished_ += got.size();
      more = !(in_flight_ == 0 && (finished_ == tasks.size() || stopping_));
    }
    for (auto& t : pool) t.join();
  }

 private:
  // A local thread: evaluates the next task until none is left or the run stops.
  void work() {
    for (;;) {
      std::size_t i;
      {
        std::unique_lock<std::mutex> lk(m_);
        if (stopping_ || next_ >= tasks_->size()) return;
        i = next_++;
        ++in_flight_;
      }
      nlohmann::json r = evaluate_piece((*tasks_)[i].box, (*tasks_)[i].parts, o_);
      std::lock_guard<std::mutex> lk(m_);
      results_.emplace_back(i, std::move(r));
      cv_.notify_all();
    }
  }

  // Hands the next tasks to the idle remote workers (under the lock).
  void send_remote() {
    Remote* remote = c_.remote;
    for (int w = 0; w < remote->workers() && next_ < tasks_->size(); ++w) {
      if (busy_.count(w) != 0) continue;
      busy_[w] = next_;
      const Task& t = (*tasks_)[next_];
      remote->send(w, task_string(t.path, t.box, t.parts, o_));
      ++next_;
      ++in_flight_;
    }
  }

  // The local results finished so far, after a short wait when there are none.
  std::vector<std::pair<std::size_t, nlohmann::json>> take(const std::function<bool()>& stop) {
    std::vector<std::pair<std::size_t, nlohmann::json>> got;
    std::unique_lock<std::mutex> lk(m_);
    if (!stopping_ && stop()) stopping_ = true;
    if (c_.remote != nullptr && !stopping_) send_remote();
    if (results_.empty()) {
      cv_.wait_for(lk, std::chrono::milliseconds(c_.remote != nullptr ? 2 : 100));
    }
    while (!results_.empty()) {
      got.push_back(std::move(results_.front()));
      results_.pop_front();
    }
    return got;
  }

  void poll_remote(std::vector<std::pair<std::size_t, nlohmann::json>>& got) {
    if (c_.remote == nullptr) return;
    while (auto r = c_.remote->poll()) {
      const nlohmann::json j = nlohmann::json::parse(r->second);
      busy_.erase(r->first);
      got.emplace_back(index_.at(j.at("path").get<std::string>()), j.at("result"));
    }
  }

  const Options& o_;
  const RunControl& c_;
  const std::vector<Task>* tasks_ = nullptr;
  std::size_t next_ = 0, finished_ = 0, in_flight_ = 0;
  std::deque<std::pair<std::size_t, nlohmann::json>> results_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::map<int, std::size_t> busy_;           // remote worker -> task
  std::map<std::string, std::size_t> index_;  // task path -> index
};

std::string fmt_eta(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::fmod(s, 60));
  } else {
    std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", std::floor(s / 3600), std::fmod(s / 60, 60));
  }
  return buf;
}

// The sampled points of the overestimation table: the centre, then a Halton sequence over
// the sides that are boxes; each a double inside the box.
std::vector<Box> sample_points(const Box& root, int n) {
  static const int primes[6] = {2, 3, 5, 7, 11, 13};
  std::vector<Box> out;
  for (int k = 0; k < n; ++k) {
    Box p = root;
    for (int i = 0; i < 6; ++i) {
      double h = 0.5;
      if (k > 0) {
        h = 0;
        double f = 1.0 / primes[i];
        for (int q = k + 1; q > 0; q /= primes[i], f /= primes[i]) h += f * (q % primes[i]);
      }
      const double x = root[i].lo() + h * (root[i].hi() - root[i].lo());
      p[i] = Interval(std::fmin(std::fmax(x, root[i].lo()), root[i].hi()));
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace

namespace {

// Finished evaluations from an earlier run of the same box (a checkpoint), by task path.
std::map<std::string, nlohmann::json> read_checkpoint(const std::filesystem::path& file,
                                                      const Atlas& a) {
  std::map<std::string, nlohmann::json> saved;
  if (file.empty() || !std::filesystem::exists(file)) return saved;
  std::ifstream in(file);
  std::stringstream buf;
  buf << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(buf.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw BadInput("checkpoint " + file.string() + " is not valid JSON; remove it to start afresh");
  }
  if (j.value("key", nlohmann::json()) != checkpoint_key(a)) {
    throw BadInput("checkpoint " + file.string() +
                   " belongs to another box, --region-boxes, --samples or build; remove it "
                   "(or pass another --checkpoint) to start afresh");
  }
  for (auto it = j["results"].begin(); it != j["results"].end(); ++it) {
    saved[it.key()] = it.value();
  }
  progress_note("certify-atlas: resuming from " + file.string() + " (" +
                std::to_string(saved.size()) + " finished evaluations)");
  return saved;
}

// One run of the atlas: the sampled points, then the tree depth by depth, every evaluation
// kept in the checkpoint.
class AtlasRun {
 public:
  using Store = std::function<void(const std::string&, nlohmann::json)>;

  AtlasRun(const Scenario& s, const Options& o, const RunControl& control)
      : o_(o), control_(control), dispatch_(o, control) {
    a_.scenario = s;
    a_.root = o.reduce_d ? reduce_d(box_of(s.enclosure())) : box_of(s.enclosure());
    a_.options = o;
    a_.nodes[""] = Node{a_.root, std::nullopt, -1, 0};
    results_ = read_checkpoint(control.checkpoint, a_);
    workers_ = std::max(1, o.threads) + (control.remote != nullptr ? control.remote->workers() : 0);
  }

  Atlas run() {
    run_samples();
    long evaluations = 0;
    std::vector<std::string> level = {""};
    for (std::size_t depth = 0; !level.empty() && !a_.stopped; ++depth) {
      level = run_depth(level, depth, evaluations);
    }
    run_factors();
    progress(evaluations, 0, 0, true);
    progress_done();
    a_.seconds = since(start_);
    return a_;
  }

 private:
  bool stop() const {
    return (control_.stop != nullptr && control_.stop->load()) ||
           (o_.time_limit > 0 && since(start_) > o_.time_limit);
  }

  // Rewritten whole (atomically) at most once a second, and at most 5% of the time when the
  // file grows large; always at the end of a depth and at a stop.
  void write_checkpoint(bool force) {
    if (control_.checkpoint.empty()) return;
    if (!force && since(last_write_) < std::max(1.0, 20 * write_cost_)) return;
    const auto t = Clock::now();
    nlohmann::json j = {{"schema", "ovmcert/atlas-checkpoint/1"},
                        {"key", checkpoint_key(a_)},
                        {"results", results_}};
    write_file_atomic(control_.checkpoint, j.dump());
    write_cost_ = since(t);
    last_write_ = Clock::now();
  }

  void progress(long done_total, std::size_t left, std::size_t depth, bool force) {
    if (ovm::quiet() || (!force && since(last_progress_) < (tty_ ? 0.5 : 10.0))) return;
    last_progress_ = Clock::now();
    const double per = evaluated_now_ > 0 ? eval_seconds_ / evaluated_now_ : 0;
    progress_redraw("certify-atlas: " + std::to_string(done_total) + " pieces done, " +
                    std::to_string(left) + " pending at depth " + std::to_string(depth) +
                    ", ETA of this depth " + fmt_eta(per * static_cast<double>(left) / workers_));
  }

  // The tasks' results into `store`: from the checkpoint, or evaluated now.
  void evaluate_all(std::vector<Task> tasks, std::size_t depth, long* done_total,
                    const Store& store) {
    std::vector<Task> todo;
    for (Task& t : tasks) {
      const auto it = results_.find(t.path);
      if (it != results_.end()) {
        store(t.path, it->second);
      } else {
        todo.push_back(std::move(t));
      }
    }
    std::size_t left = todo.size();
    auto done = [&](std::size_t i, nlohmann::json r) {
      eval_seconds_ += r.value("seconds", 0.0);
      ++evaluated_now_;
      ++*done_total;
      --left;
      results_[todo[i].path] = r;
      store(todo[i].path, std::move(r));
      write_checkpoint(false);
      progress(*done_total, left, depth, false);
    };
    dispatch_.run(todo, done, [this] { return stop(); });
    write_checkpoint(true);
  }

  // The sampled points first, so that the overestimation table has them however the run
  // ends.
  void run_samples() {
    bool point = true;
    for (const Interval& x : a_.root) point = point && x.is_point();
    const std::vector<Box> pts = sample_points(a_.root, point ? 0 : o_.samples);
    std::vector<Task> tasks;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      tasks.push_back({"sample:" + std::to_string(k), pts[k], part_names()});
    }
    long done_total = 0;
    a_.samples.resize(pts.size());
    evaluate_all(tasks, 0, &done_total, [&](const std::string& p, nlohmann::json r) {
      const std::size_t k = std::stoul(p.substr(7));
      a_.samples[k] = {{"point", box_json(pts[k])}, {"result", std::move(r)}};
    });
    for (const auto& smp : a_.samples) a_.stopped = a_.stopped || smp.is_null();
  }

  // Every evaluated leaf without a factor of its own (it did not run the barrier part)
  // computes it on its own box, once the tree is done (task "factor:<path>").
  void run_factors() {
    if (a_.stopped) return;
    std::vector<Task> tasks;
    for (const auto& [p, n] : a_.nodes) {
      if (n.split_param < 0 && n.result && !(*n.result)["parts"].contains(factor_part())) {
        tasks.push_back({"factor:" + p, n.box, {factor_part()}});
      }
    }
    long done_total = 0;
    evaluate_all(tasks, 0, &done_total, [&](const std::string& p, nlohmann::json r) {
      (*a_.nodes.at(p.substr(7)).result)["parts"][factor_part()] = r["parts"][factor_part()];
    });
    if (stop()) a_.stopped = true;
  }

  // Evaluates the nodes of one depth (within --max-pieces) and splits those whose fate is
  // "split"; returns the next depth's nodes.
  std::vector<std::string> run_depth(const std::vector<std::string>& level, std::size_t depth,
                                     long& evaluations) {
    std::vector<Task> tasks;
    for (const std::string& p : level) {
      if (evaluations + static_cast<long>(tasks.size()) >= o_.max_pieces) break;
      tasks.push_back({p, a_.nodes.at(p).box, parts_to_run(a_, p)});
    }
    evaluations += static_cast<long>(tasks.size());
    long done_total = evaluations - static_cast<long>(tasks.size());
    evaluate_all(tasks, depth, &done_total,
                 [&](const std::string& p, nlohmann::json r) { a_.nodes.at(p).result = r; });
    std::vector<std::string> next;
    for (const std::string& p : level) {
      Node& n = a_.nodes.at(p);
      if (!n.result) {
        a_.stopped = a_.stopped || stop();
        continue;
      }
      if (fate(a_, p) != "split") continue;
      n.split_param = split_for(a_.root, n.box, open_parts(a_, p), &n.split_at);
      const auto [l, r] = split_box(n.box, n.split_param, n.split_at);
      a_.nodes[p + "0"] = Node{l, std::nullopt, -1, 0};
      a_.nodes[p + "1"] = Node{r, std::nullopt, -1, 0};
      next.push_back(p + "0");
      next.push_back(p + "1");
    }
    if (stop()) a_.stopped = true;
    return a_.stopped ? std::vector<std::string>{} : next;
  }

  const Clock::time_point start_ = Clock::now();
  const Options& o_;
  const RunControl& control_;
  Atlas a_;
  std::map<std::string, nlohmann::json> results_;
  Dispatcher dispatch_;
  Clock::time_point last_write_ = Clock::now(), last_progress_ = Clock::now();
  double write_cost_ = 0, eval_seconds_ = 0;
  long evaluated_now_ = 0;
  int workers_ = 1;
  const bool tty_ = ::isatty(2) != 0;
};

}  // namespace

Atlas run_atlas(const Scenario& s, const Options& o, const RunControl& control) {
  return AtlasRun(s, o, control).run();
}

}  // namespace ovm::atlas
