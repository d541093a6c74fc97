#include "ovm/certificates/sharpness.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "ovm/certificates/claim_graph.hpp"
#include "ovm/certificates/constants.hpp"
#include "ovm/certificates/guard.hpp"
#include "ovm/io/figure.hpp"
#include "ovm/model/barrier_model.hpp"
#include "ovm/model/model.hpp"

namespace ovm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A knob of the danger region and the direction in which the claim gets harder: m grows
// (a wider, flatter transition), c shrinks (the region reaches smaller gaps).
struct Knob {
  std::string name;
  double paper;
  bool bad_is_up;
  double bad_limit, good_limit;
  DangerShape shape(double v) const {
    return name == "m" ? DangerShape{Interval(v), Interval(0.5)}
                       : DangerShape{Interval(1.0), Interval(v)};
  }
  double bad_step(double v) const { return bad_is_up ? 2 * v : v / 2; }
  double good_step(double v) const { return bad_is_up ? v / 2 : 2 * v; }
  bool beyond_bad(double v) const { return bad_is_up ? v > bad_limit : v < bad_limit; }
  bool beyond_good(double v) const { return bad_is_up ? v < good_limit : v > good_limit; }
  bool on_good_side(double a, double b) const { return bad_is_up ? a < b : a > b; }
};

bool close(double a, double b, double tol) {
  return std::fabs(b - a) <= tol * std::fabs(a);
}

// The runs of one bracket: proofs on p, refutations at `at` (p itself when `same`), every run
// recorded in the bracket r.
struct BracketSearch {
  const Params<Interval>& p;
  const Params<Interval>& at;
  bool same;
  const Knob& k;
  const BracketOptions& o;
  ShapeBracket r;

  bool prove(double v) {
    r.trials.push_back(try_shape(p, k.shape(v), v, o.threads));
    return r.trials.back().proved;
  }
  const std::vector<ShapeTrial>& refute_runs() const { return same ? r.trials : r.refute_trials; }
  bool refute(double v) {
    const std::vector<ShapeTrial>& runs = refute_runs();
    auto known =
        std::find_if(runs.begin(), runs.end(), [&](const ShapeTrial& t) { return t.value == v; });
    ShapeTrial t = known != runs.end() ? *known : try_shape(at, k.shape(v), v, o.threads);
    if (known == runs.end()) (same ? r.trials : r.refute_trials).push_back(t);
    if (t.refuted && (!r.refuted || k.on_good_side(v, r.refuted->value))) r.refuted = t;
    return t.refuted;
  }

  // From the paper's value, doubling or halving to the first value on the other side: a proved
  // value and one not proved beside it (either missing when the search met its limit).
  std::pair<std::optional<double>, std::optional<double>> first_ends() {
    std::optional<double> good, not_good;
    if (prove(k.paper)) {
      good = k.paper;
      for (double v = k.bad_step(k.paper); !k.beyond_bad(v); v = k.bad_step(v)) {
        if (!prove(v)) return {good, v};
        good = v;
      }
      return {good, not_good};
    }
    not_good = k.paper;
    for (double v = k.good_step(k.paper); !k.beyond_good(v); v = k.good_step(v)) {
      if (prove(v)) return {v, not_good};
      not_good = v;
    }
    return {good, not_good};
  }

  // The proved end bisected (over a box only to the piece tolerance).
  double bisect_proved(double lo, double hi) {
    const double proof_tol = same ? o.rel_tol : std::fmax(o.rel_tol, o.piece_rel_tol);
    while (!close(lo, hi, proof_tol)) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      (prove(mid) ? lo : hi) = mid;
    }
    return lo;
  }

  // The refuted end, searched from the first value that was not proved.
  std::optional<double> first_refuted(double not_good) {
    for (double v = not_good; !k.beyond_bad(v); v = k.bad_step(v)) {
      if (refute(v)) return v;
    }
    return std::nullopt;
  }

  // From the known value nearest the refuted one that did not refute (the proved end holds
  // at `at` too, so it does not refute), bisected with "refuted".
  void bisect_refuted(double good, double bad) {
    double a = good;
    for (const ShapeTrial& u : refute_runs()) {
      if (!u.refuted && k.on_good_side(a, u.value) && k.on_good_side(u.value, bad)) a = u.value;
    }
    for (double b = bad; !close(a, b, o.rel_tol);) {
      const double mid = 0.5 * (a + b);
      if (mid == a || mid == b) break;
      (refute(mid) ? b : a) = mid;
    }
  }
};

// The proved end: from the paper's value, doubling or halving to a value that is not proved,
// then bisected with "proved" on p. The refuted end: from there on, to a value refuted at
// `at` (p itself, or the centre of a parameter box, where a witness can be strictly positive),
// then bisected with "refuted". At a point one run serves both.
ShapeBracket search(const Params<Interval>& p, const Params<Interval>& at, bool same, const Knob& k,
                    const BracketOptions& o) {
  BracketSearch b{p, at, same, k, o, {}};
  b.r.knob = k.name;
  b.r.paper = k.paper;
  const auto [good, not_good] = b.first_ends();
  if (good) b.r.limit = *good;
  if (!good || !not_good) return b.r;  // never proved, or proved up to the cap
  const double proved = b.bisect_proved(*good, *not_good);
  b.r.proved = proved;
  const std::optional<double> bad = b.first_refuted(*not_good);
  if (!bad) {
    b.r.limit = k.bad_limit;
    return b.r;
  }
  b.bisect_refuted(proved, *bad);
  return b.r;
}

// The pieces of a parameter box: `splits` rounds of bisection of every piece across its
// relatively widest parameter; a point is one piece.
std::vector<Params<Interval>> pieces_of(const Params<Interval>& p, int splits) {
  std::vector<Params<Interval>> pieces{p};
  for (int i = 0; i < splits; ++i) {
    std::vector<Params<Interval>> next;
    for (const Params<Interval>& q : pieces) {
      Params<Interval> left, right;
      if (bisect_widest(q, left, right)) {
        next.push_back(left);
        next.push_back(right);
      } else {
        next.push_back(q);
      }
    }
    pieces = std::move(next);
  }
  return pieces;
}

struct Piece {
  Params<Interval> q;
  ShapeBracket m, c;
  WidthCover cover;
  bool cover_run = false;  // the claim was proved at m = 1, so [1, m proved] was covered
  Interval phi_lower, phi_dagger_min, varpi_dagger, fprime_bound, fprime_sup;
};

std::string param_text(const Params<Interval>& q) {
  std::string out;
  const std::pair<const char*, const Interval*> fields[] = {{"alpha", &q.alpha}, {"beta", &q.beta},
                                                            {"d", &q.d},         {"v0", &q.v0},
                                                            {"x0", &q.x0},       {"y0", &q.y0}};
  for (const auto& [name, x] : fields) {
    if (!out.empty()) out += ", ";
    out += std::string(name) + " = " +
           // A piece of a proved "for every parameter" statement is printed inward.
           (x->is_point() ? fmt_double(x->lo())
                          : "[" + fmt_upper(x->lo(), 6) + ", " + fmt_lower(x->hi(), 6) + "]");
  }
  return out;
}

nlohmann::json trial_json(const ShapeTrial& t) {
  nlohmann::json j = {{"value", t.value},
                      {"sup_digamma", interval_pair(t.sup)},
                      {"proved", t.proved},
                      {"refuted", t.refuted}};
  if (t.refuted) {
    j["witness"] = {{"x", t.x}, {"y", t.y}, {"digamma", interval_json(t.at_witness)}};
  }
  if (!t.why.empty()) j["why"] = t.why;
  return j;
}

nlohmann::json bracket_json(const ShapeBracket& b) {
  nlohmann::json j = {{"knob", b.knob},
                      {"paper", b.paper},
                      {"evaluations", b.trials.size() + b.refute_trials.size()}};
  j["proved"] = b.proved ? nlohmann::json(*b.proved) : nlohmann::json();
  j["refuted"] = b.refuted ? trial_json(*b.refuted) : nlohmann::json();
  if (!b.refuted) j["searched_to"] = b.limit;
  nlohmann::json trials = nlohmann::json::array(), at_centre = nlohmann::json::array();
  for (const ShapeTrial& t : b.trials) trials.push_back(trial_json(t));
  for (const ShapeTrial& t : b.refute_trials) at_centre.push_back(trial_json(t));
  j["trials"] = trials;
  if (!b.refute_trials.empty()) j["trials_at_centre"] = at_centre;
  return j;
}

std::optional<double> refuted_value(const ShapeBracket& b) {
  if (!b.refuted) return std::nullopt;
  return b.refuted->value;
}
std::string fmt_ratio(const Interval& a, const Interval& b) {
  const Interval r = enclosure_or_whole([&] { return a / b; });
  return "[" + fmt_lower(r.lo(), 6) + ", " + fmt_upper(r.hi(), 6) + "]";
}
std::string fmt_opt(const std::optional<double>& v) {
  return v ? fmt_double(*v) : std::string("none");
}

// digamma's sup against one knob at the centre of the box, for the figure.
nlohmann::json sweep(const Params<Interval>& centre, const Knob& k, double from, double to,
                     int points, int threads) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < points; ++i) {
    const double v = from + (to - from) * i / std::max(1, points - 1);
    const ShapeTrial t = try_shape(centre, k.shape(v), v, threads);
    if (std::isfinite(t.sup.lo()) && std::isfinite(t.sup.hi())) {
      rows.push_back({v, t.sup.lo(), t.sup.hi()});
    }
  }
  return rows;
}

Knob width_knob(const BracketOptions& o) {
  return {"m", 1.0, true, o.m_cap, 0x1p-20};
}
Knob cut_knob(const BracketOptions& o) {
  return {"c", 0.5, false, o.c_floor, 64.0};
}

bool is_point_box(const Params<Interval>& p) {
  return p.alpha.is_point() && p.beta.is_point() && p.d.is_point() && p.v0.is_point() &&
         p.x0.is_point() && p.y0.is_point();
}

}  // namespace

std::optional<Interval> digamma_at_witness(const Params<Interval>& p, const DangerShape& shape,
                                           double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const BarrierConstants<Interval> b = shaped_barrier_constants(p, shape);
  if (!(std::fabs(y) <= b.ybar.lo())) return std::nullopt;
  const Interval Y(y);
  const Derivs ph = phi_enclosure(p, b, Y);
  if (!(x >= (shape.c * b.phi_lower).hi() && x <= ph.value.lo())) return std::nullopt;
  return digamma_from(p, Interval(x), Y, ph.d1);
}

ShapeTrial try_shape(const Params<Interval>& p, const DangerShape& shape, double value,
                     int threads) {
  ShapeTrial t;
  t.value = value;
  try {
    const Region2dMaximum m = certify_digamma_max(p, shape, 30000, threads);
    t.sup = m.value;
    t.proved = m.value.hi() <= 0;
    if (!t.proved && m.attained > 0) {
      const std::optional<Interval> w = digamma_at_witness(p, shape, m.argmax_x, m.argmax_y);
      if (w && w->lo() > 0) {
        t.refuted = true;
        t.x = m.argmax_x;
        t.y = m.argmax_y;
        t.at_witness = *w;
      }
    }
  } catch (const DomainError& e) {
    t.sup = Interval::whole();
    t.why = e.what();
  }
  return t;
}

Params<Interval> centre_of(const Params<Interval>& p) {
  const Params<double> m = midpoint(p);
  return make_params(Interval(m.alpha), Interval(m.beta), Interval(m.d), Interval(m.v0),
                     Interval(m.x0), Interval(m.y0));
}

ShapeBracket bracket_width(const Params<Interval>& p, const BracketOptions& o) {
  const bool point = is_point_box(p);
  return search(p, point ? p : centre_of(p), point, width_knob(o), o);
}
ShapeBracket bracket_cut(const Params<Interval>& p, const BracketOptions& o) {
  const bool point = is_point_box(p);
  return search(p, point ? p : centre_of(p), point, cut_knob(o), o);
}

WidthCover cover_width(const Params<Interval>& p, double hi, int max_pieces, int threads) {
  WidthCover w;
  std::vector<Interval> stack{Interval(1.0, hi)};  // the leftmost piece last
  while (!stack.empty() && w.pieces < max_pieces) {
    const Interval M = stack.back();
    stack.pop_back();
    ++w.pieces;
    bool ok = false;
    try {
      ok = certify_digamma_max(p, DangerShape{M, Interval(0.5)}, 2000, threads).value.hi() <= 0;
    } catch (const DomainError&) {
      ok = false;
    }
    if (ok) {
      w.proved_to = M.hi();
      continue;
    }
    const double mid = M.mid();
    if (!(mid > M.lo() && mid < M.hi()) || M.width() <= 1e-9 * M.hi()) break;
    stack.emplace_back(mid, M.hi());
    stack.emplace_back(M.lo(), mid);
  }
  w.complete = w.proved_to >= hi;
  return w;
}

void validate_sharpness_options(const SharpnessOptions& o) {
  const BracketOptions& b = o.bracket;
  if (!(b.rel_tol >= 1e-12 && b.rel_tol <= 0.5)) {
    throw BadInput("--rel-tol must be in [1e-12, 0.5], got " + fmt_double(b.rel_tol));
  }
  if (!(b.piece_rel_tol >= 1e-12 && b.piece_rel_tol <= 0.5)) {
    throw BadInput("--piece-rel-tol must be in [1e-12, 0.5], got " + fmt_double(b.piece_rel_tol));
  }
  if (!(b.m_cap >= 2 && b.m_cap <= 4096)) {
    throw BadInput("--m-cap must be in [2, 4096], got " + fmt_double(b.m_cap));
  }
  if (!(b.c_floor >= 0x1p-60 && b.c_floor <= 0.25)) {
    throw BadInput("--c-floor must be in [2^-60, 0.25], got " + fmt_double(b.c_floor));
  }
  if (b.threads < 0 || b.threads > 1024) {
    throw BadInput("--threads must be in [0, 1024] (0: every hardware thread), got " +
                   std::to_string(b.threads));
  }
  if (o.splits < 0 || o.splits > 6) {
    throw BadInput("--splits must be in [0, 6] (2^splits pieces of a box), got " +
                   std::to_string(o.splits));
  }
  if (o.figure_points < 0 || o.figure_points > 400) {
    throw BadInput("--figure-points must be in [0, 400], got " + std::to_string(o.figure_points));
  }
}

namespace {

// One piece of the parameter box: both brackets, the width cover and the enclosures beside
// them; the brackets' time in *m_seconds and *c_seconds.
Piece run_piece(const Params<Interval>& q, const SharpnessOptions& o, double* m_seconds,
                double* c_seconds) {
  Piece pc;
  pc.q = q;
  const auto start = std::chrono::steady_clock::now();
  pc.m = bracket_width(q, o.bracket);
  pc.cover_run = pc.m.proved && *pc.m.proved >= 1;
  if (pc.cover_run) pc.cover = cover_width(q, *pc.m.proved, 256, o.bracket.threads);
  const auto middle = std::chrono::steady_clock::now();
  pc.c = bracket_cut(q, o.bracket);
  *m_seconds += std::chrono::duration<double>(middle - start).count();
  *c_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - middle).count();
  pc.phi_lower = enclosure_or_whole([&] { return phi_lower(q); });
  pc.phi_dagger_min = enclosure_or_whole([&] {
    const BarrierConstants<Interval> b = barrier_constants(q);
    return phi_dagger(q, b.K0, b.ybar);
  });
  pc.varpi_dagger = enclosure_or_whole([&] { return varpi_dagger(q); });
  pc.fprime_bound = enclosure_or_whole([&] { return fprime_bound_paper(q); });
  pc.fprime_sup = enclosure_or_whole([&] { return certify_fprime_sup(q).value; });
  return pc;
}

// Over the box: the hull of the pieces' enclosures for the functions of the parameters, and
// the worst case for the thresholds: inf over the box of the sharp m (and of the sharp
// width), sup over the box of the sharp c. A proof on a piece holds for all its parameters,
// a refutation at a piece's centre bounds the worst case on the other side.
struct BoxSummary {
  bool all_m_proved = true, all_m_refuted = true, all_c_proved = true, all_c_refuted = true;
  double m_every = kInf, m_ref_min = kInf, c_every = -kInf, c_ref_max = 0;
  double vs_lo = kInf, vs_hi = kInf;
  Interval k_pl, k_pds, k_vd, k_fpb, k_fps;  // the hulls
  Interval r_pl, r_fp;  // phi_lower / phi_dagger(ybar), fprime_bound / sup abs(f'), by piece
};

void add_thresholds(BoxSummary& b, const Piece& pc) {
  b.all_m_proved = b.all_m_proved && pc.cover_run;
  b.all_m_refuted = b.all_m_refuted && pc.m.refuted.has_value();
  b.all_c_proved = b.all_c_proved && pc.c.proved.has_value();
  b.all_c_refuted = b.all_c_refuted && pc.c.refuted.has_value();
  if (pc.cover_run) {
    b.m_every = std::fmin(b.m_every, pc.cover.proved_to);
    b.vs_lo = std::fmin(b.vs_lo, (pc.cover.proved_to * pc.varpi_dagger).lo());
  }
  if (pc.m.refuted) {
    b.m_ref_min = std::fmin(b.m_ref_min, pc.m.refuted->value);
    const Interval vd_at = enclosure_or_whole([&] { return varpi_dagger(centre_of(pc.q)); });
    b.vs_hi = std::fmin(b.vs_hi, (pc.m.refuted->value * vd_at).hi());
  }
  if (pc.c.proved) b.c_every = std::fmax(b.c_every, *pc.c.proved);
  if (pc.c.refuted) b.c_ref_max = std::fmax(b.c_ref_max, pc.c.refuted->value);
}

void add_hulls(BoxSummary& b, const Piece& pc, bool first) {
  auto h = [&](Interval& acc, const Interval& v) { acc = first ? v : Interval::hull(acc, v); };
  h(b.k_pl, pc.phi_lower);
  h(b.k_pds, pc.phi_dagger_min);
  h(b.k_vd, pc.varpi_dagger);
  h(b.k_fpb, pc.fprime_bound);
  h(b.k_fps, pc.fprime_sup);
}

void add_ratios(BoxSummary& b, const Piece& pc, bool first) {
  const Interval a1 = enclosure_or_whole([&] { return pc.phi_lower / pc.phi_dagger_min; });
  const Interval a2 = enclosure_or_whole([&] { return pc.fprime_bound / pc.fprime_sup; });
  b.r_pl = first ? a1 : Interval::hull(b.r_pl, a1);
  b.r_fp = first ? a2 : Interval::hull(b.r_fp, a2);
}

BoxSummary summarise(const std::vector<Piece>& pieces) {
  BoxSummary b;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    add_thresholds(b, pieces[i]);
    add_hulls(b, pieces[i], i == 0);
  }
  for (std::size_t i = 0; i < pieces.size(); ++i) add_ratios(b, pieces[i], i == 0);
  return b;
}

// The state of the part: the pieces, their summary over the box and the phrases the claims,
// findings and page share.
struct SharpCtx {
  SharpCtx(const Scenario& s, const SharpnessOptions& opt)
      : o(opt), p(s.enclosure()), box(s.is_box()) {}
  const SharpnessOptions& o;
  Params<Interval> p;
  bool box = false;
  std::vector<Piece> pieces;
  double m_seconds = 0, c_seconds = 0;  // the brackets' time, reported as the claims'
  BoxSummary sum;
  Interval k_mf, k_vs, k_cf;  // the sharp width factor, width and cut factor
  std::string where, at_centre, refute_how;
  nlohmann::json m_witnesses = nlohmann::json::array(), c_witnesses = nlohmann::json::array();
};

SharpCtx sharpness_context(const Scenario& s, const SharpnessOptions& o) {
  SharpCtx x(s, o);
  for (const Params<Interval>& q : pieces_of(x.p, x.box ? o.splits : 0)) {
    x.pieces.push_back(run_piece(q, o, &x.m_seconds, &x.c_seconds));
  }
  x.sum = summarise(x.pieces);
  const BoxSummary& b = x.sum;
  x.k_mf = b.all_m_proved ? Interval(b.m_every, b.m_ref_min) : Interval::whole();
  x.k_vs = b.all_m_proved ? Interval(b.vs_lo, b.vs_hi) : Interval::whole();
  x.k_cf = b.all_c_proved ? Interval(b.c_ref_max, b.c_every) : Interval::whole();
  x.where = x.box
                ? " for every parameter of the box (" + std::to_string(x.pieces.size()) + " pieces)"
                : "";
  x.at_centre = x.box ? " at the centre of a piece" : "";
  for (const Piece& pc : x.pieces) {
    if (pc.m.refuted) x.m_witnesses.push_back(trial_json(*pc.m.refuted));
    if (pc.c.refuted) x.c_witnesses.push_back(trial_json(*pc.c.refuted));
  }
  x.refute_how =
      "a refutation is the prover's best point (x, y) re-evaluated by plain interval arithmetic "
      "(phi_enclosure): inside the region and digamma > 0 for every parameter of " +
      std::string(x.box ? "the point at a piece's centre" : "the scenario");
  return x;
}

std::vector<Constant> sharpness_constants(const SharpCtx& x) {
  const BoxSummary& b = x.sum;
  const bool box = x.box;
  const std::string over = box ? " (hull over the pieces of the box)" : "";
  return {
      {"phi_lower", b.k_pl, "the paper's lower bound of phi_dagger (E:uphidef)" + over},
      {"phi_lower_sharp", b.k_pds,
       "the sharp inf of phi_dagger on [-ybar, ybar] = phi_dagger(ybar)" + over},
      {"varpi_dagger", b.k_vd, "the paper's transition width (E:varpidef)" + over},
      {"varpi_factor_sharp", x.k_mf,
       std::string(box ? "inf over the box of the " : "the ") +
           "sup of m such that E:digammaclaim holds for every varpi in [1, m] varpi_dagger"},
      {"varpi_sharp", x.k_vs,
       std::string(box ? "inf over the box of " : "") +
           "varpi_factor_sharp varpi_dagger: the sharp transition width"},
      {"cut_factor_sharp", x.k_cf,
       std::string(box ? "sup over the box of the " : "the ") +
           "inf of c such that E:digammaclaim holds on x >= c phi_lower (the paper: 1/2)"},
      {"fprime_bound_paper", b.k_fpb,
       "the paper's bound on sup abs(f') over R (E:fprimebound)" + over},
      {"fprime_sup", b.k_fps, "the sharp sup abs(f') over R, branch and bound" + over},
  };
}

nlohmann::json pieces_json(const SharpCtx& x) {
  nlohmann::json rows = nlohmann::json::array();
  for (const Piece& pc : x.pieces) {
    nlohmann::json j = {{"parameters", param_text(pc.q)},
                        {"m", bracket_json(pc.m)},
                        {"c", bracket_json(pc.c)},
                        {"phi_lower", interval_pair(pc.phi_lower)},
                        {"phi_lower_sharp", interval_pair(pc.phi_dagger_min)},
                        {"varpi_dagger", interval_pair(pc.varpi_dagger)},
                        {"fprime_bound_paper", interval_pair(pc.fprime_bound)},
                        {"fprime_sup", interval_pair(pc.fprime_sup)}};
    if (pc.cover_run) {
      j["m_cover"] = {{"proved_to", pc.cover.proved_to},
                      {"pieces", pc.cover.pieces},
                      {"complete", pc.cover.complete}};
    }
    rows.push_back(j);
  }
  return rows;
}

// ----------------------------------------------------------------------------- claims

// The transition width.
Claim claim_width(SharpCtx& x, const ClaimUses&) {
  const BracketOptions& o = x.o.bracket;
  Claim cl;
  cl.id = "E:digammaclaim[varpi]";
  if (!x.sum.all_m_proved) {
    cl.statement =
        "E:digammaclaim with varpi = m varpi_dagger: not proved at the paper's m = 1" + x.where;
    cl.verdict = Verdict::inconclusive;
  } else {
    cl.statement =
        "E:digammaclaim with varpi = m varpi_dagger (cut x >= phi_lower/2) holds for "
        "every m in [1, " +
        fmt_lower(x.sum.m_every, 6) + "]" + x.where +
        (x.m_witnesses.empty() ? "; no m up to the cap " + fmt_short(o.m_cap) + " refutes it"
                               : " and fails at m = " + fmt_double(x.sum.m_ref_min) + x.at_centre +
                                     " (a witness where digamma > 0, re-checked)");
    cl.verdict = Verdict::proved;
  }
  cl.method =
      "the region prover with varpi = m varpi_dagger: m doubled from 1 to a value not "
      "proved, then to one refuted; the proved end bisected to rel. " +
      fmt_short(x.box ? std::fmax(o.rel_tol, o.piece_rel_tol) : o.rel_tol) +
      ", the refuted end to rel. " + fmt_short(o.rel_tol) + "; " + x.refute_how +
      "; every m in [1, m proved] at once by a cover of m-intervals (m is not known "
      "to act monotonically)";
  cl.details = {{"pieces", x.pieces.size()}, {"refutations", x.m_witnesses}};
  return cl;
}

// The cut.
Claim claim_cut(SharpCtx& x, const ClaimUses&) {
  Claim cl;
  cl.id = "E:digammaclaim[cut]";
  if (!x.sum.all_c_proved) {
    cl.statement =
        "E:digammaclaim with the cut x >= c phi_lower: not proved for any c up to 64" + x.where;
    cl.verdict = Verdict::inconclusive;
  } else {
    cl.statement =
        "E:digammaclaim on {c phi_lower <= x <= phi(y), abs(y) <= ybar} (varpi = varpi_dagger) "
        "holds for every c >= " +
        fmt_upper(x.sum.c_every, 6) + x.where +
        (x.c_witnesses.empty() ? "; no c down to " + fmt_short(x.o.bracket.c_floor) + " refutes it"
                               : " and fails at c = " + fmt_double(x.sum.c_ref_max) + x.at_centre +
                                     " (a witness where digamma > 0, re-checked)");
    cl.verdict = Verdict::proved;
  }
  cl.method =
      "the region prover with x_min = c phi_lower: c halved from 1/2 to a value not "
      "proved, then to one refuted, both ends bisected as for the width; the region "
      "shrinks as c grows, so a proof at c holds for every larger c; " +
      x.refute_how;
  cl.details = {{"pieces", x.pieces.size()}, {"refutations", x.c_witnesses}};
  return cl;
}

// Both claims run the region prover on the shaped barrier, whose phi_dagger part is enclosed
// on a y-interval from its ends (phi_enclosure): that needs phi_dagger decreasing, which the
// barrier part proves (L:stochasticbarrier; resolved by certify-all, listed in
// details.uses_elsewhere by a run of this part alone).
const std::vector<ClaimRule<SharpCtx>>& sharpness_rules() {
  static const std::string decreasing =
      "L:stochasticbarrier: phi_dagger is enclosed from the ends of a y-interval, which needs it "
      "decreasing";
  static const std::vector<ClaimRule<SharpCtx>> rules = {
      {{"E:digammaclaim[varpi]", {"L:stochasticbarrier"}, decreasing}, claim_width},
      {{"E:digammaclaim[cut]", {"L:stochasticbarrier"}, decreasing}, claim_cut},
  };
  return rules;
}

// ---------------------------------------------------------------------------- findings

// Findings for the paper: how loose each choice is.
std::string finding_width(const SharpCtx& x) {
  const BoxSummary& b = x.sum;
  std::string f = "Transition width: E:digammaclaim holds for every varpi in [1, " +
                  fmt_lower(b.m_every, 6) + "] varpi_dagger" + x.where;
  if (!b.all_m_proved) return f + ": not proved at the paper's varpi_dagger.";
  if (x.m_witnesses.empty())
    return f + "; no refutation up to m = " + fmt_short(x.o.bracket.m_cap) + ".";
  const ShapeTrial* t = nullptr;
  for (const Piece& pc : x.pieces) {
    if (pc.m.refuted && pc.m.refuted->value == b.m_ref_min) t = &*pc.m.refuted;
  }
  // The largest w with every varpi in [varpi_dagger, w] admissible lies in [m_every,
  // m_ref_min] varpi_dagger, so the ratio is printed outward.
  const Interval ratio = Interval(1.0) / Interval(b.m_every, b.m_ref_min);
  return f + " and fails at " + fmt_double(b.m_ref_min) + " varpi_dagger" + x.at_centre +
         ": the paper's varpi_dagger is " + fmt_lower(ratio.lo(), 6) + " to " +
         fmt_upper(ratio.hi(), 6) +
         " of the largest width up to which every transition width is admissible" +
         (x.box ? " (worst case over the box)" : "") + ". Witness: (x, y) = (" + fmt_double(t->x) +
         ", " + fmt_double(t->y) + "), digamma in " + fmt_interval(t->at_witness) +
         " at m = " + fmt_double(t->value) +
         "; x is at the cut, so the width and the cut trade against each other.";
}

std::string finding_cut(const SharpCtx& x) {
  const BoxSummary& b = x.sum;
  std::string f =
      "Cut: the claim holds on x >= c phi_lower for every c >= " + fmt_upper(b.c_every, 6) +
      x.where + " (the paper's c = 1/2)";
  if (!b.all_c_proved) return f + ": not proved for any c.";
  if (x.c_witnesses.empty())
    return f + "; no refutation down to c = " + fmt_short(x.o.bracket.c_floor) + ".";
  const Interval factor = Interval(0.5) / Interval(b.c_ref_max, b.c_every);
  return f + " and fails at c = " + fmt_double(b.c_ref_max) + x.at_centre +
         ": the paper's cut phi_lower/2 could be lowered by a factor between " +
         fmt_lower(factor.lo(), 6) + " and " + fmt_upper(factor.hi(), 6) +
         (x.box ? " (worst case over the box)" : "") + ".";
}

std::string finding_phi_lower(const SharpCtx& x) {
  return "phi_lower = " + fmt_interval(x.sum.k_pl) +
         " against the sharp inf phi_dagger(ybar) = " + fmt_interval(x.sum.k_pds) +
         ": phi_lower is " + fmt_ratio(x.sum.r_pl, Interval(1.0)) + " of the sharp value" +
         (x.box ? " (over the pieces)" : "") + ".";
}

// sup |f'| = 3 sqrt(3) / (8 sqrt(alpha beta)) (at y^2 = beta/(3 alpha)), which is the second
// term of E:fprimebound: the paper's bound exceeds it by its first term 1/sqrt(alpha beta).
std::string fprime_excess(const SharpCtx& x) {
  if (x.box) return "";
  const Interval diff = x.sum.k_fpb - x.sum.k_fps;
  const Interval first_term = enclosure_or_whole([&] { return 1.0 / sqrt(x.p.alpha * x.p.beta); });
  if (!diff.overlaps(first_term)) return "";
  return " The excess fprime_bound_paper - sup abs(f') in " + fmt_interval(diff) +
         " meets 1/sqrt(alpha beta) = " + fmt_interval(first_term) +
         ": the paper's second term (alpha/8) sqrt(27/(alpha^3 beta)) = 3 sqrt(3)/(8 "
         "sqrt(alpha beta)) is sup abs(f') itself (at y^2 = beta/(3 alpha)), so the first "
         "term can be dropped.";
}

std::string finding_fprime(const SharpCtx& x, const std::string& excess) {
  return "fprime_bound_paper = " + fmt_interval(x.sum.k_fpb) +
         " bounds sup abs(f') over R (E:fprimebound, used in K_phi_dagger_2), which is " +
         fmt_interval(x.sum.k_fps) + ": the paper's bound is " +
         fmt_ratio(x.sum.r_fp, Interval(1.0)) + " times the sharp value" +
         (x.box ? " (over the pieces)" : "") + "." + excess;
}

void add_findings(Certificate& c, const SharpCtx& x) {
  add_finding(c, [&] { return finding_width(x); });
  add_finding(c, [&] { return finding_cut(x); });
  add_finding(c, [&] { return finding_phi_lower(x); });
  const std::string excess = fprime_excess(x);
  add_finding(c, [&] { return finding_fprime(x, excess); });
}

// digamma's sup against m and c at the centre of the box, for the figure.
void add_sweeps(Certificate& c, const SharpCtx& x) {
  const SharpnessOptions& o = x.o;
  if (o.figure_points <= 0) return;
  const Params<Interval> centre = centre_of(x.p);
  const Piece& first = x.pieces.front();
  const double m_to = 1.5 * (first.m.refuted ? first.m.refuted->value : first.m.limit);
  const double c_from = 0.5 * (first.c.refuted ? first.c.refuted->value : o.bracket.c_floor);
  c.extra["sweep_m"] = sweep(centre, width_knob(o.bracket), 0.25, std::fmax(m_to, 2.0),
                             o.figure_points, o.bracket.threads);
  c.extra["sweep_c"] =
      sweep(centre, cut_knob(o.bracket), c_from, 1.0, o.figure_points, o.bracket.threads);
}

// ---------------------------------------------------------------------------- markdown

std::string md_piece_row(std::size_t i, const Piece& pc) {
  std::ostringstream md;
  md << "| " << i << " " << md_cell(param_text(pc.q)) << " | "
     << (pc.cover_run ? fmt_lower(pc.cover.proved_to, 6) : std::string("-")) << " | "
     << (pc.m.proved ? fmt_lower(*pc.m.proved) : std::string("none")) << " | "
     << fmt_opt(refuted_value(pc.m)) << " | "
     << (pc.m.refuted ? "(" + fmt_double(pc.m.refuted->x) + ", " + fmt_double(pc.m.refuted->y) + ")"
                      : std::string("-"))
     << " | " << fmt_opt(refuted_value(pc.c)) << " | "
     << (pc.c.proved ? fmt_upper(*pc.c.proved) : std::string("none")) << " | "
     << pc.m.trials.size() + pc.m.refute_trials.size() + pc.c.trials.size() +
            pc.c.refute_trials.size() + static_cast<std::size_t>(pc.cover.pieces)
     << " |\n";
  return md.str();
}

// A table per piece.
std::string md_brackets(const SharpCtx& x) {
  std::ostringstream md;
  md << "## Brackets\n\n"
        "The transition width `varpi = m varpi_dagger` (the paper: m = 1) and the cut `x >= c "
        "phi_lower` (the paper: c = 1/2). *Every m to* is proved for every m in [1, that value] "
        "at once (a cover of m-intervals); *proved at* is the single value where the bisection "
        "of the proved end stopped (both for every parameter of the piece); *refuted at* has a "
        "witness (x, y) where the interval enclosure of digamma, re-evaluated, is > 0 (over a "
        "box: at the centre of the piece).\n\n"
        "| piece | every m to | m proved at | m refuted at | witness (x, y) | c refuted at | "
        "c proved at | runs |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < x.pieces.size(); ++i) md << md_piece_row(i, x.pieces[i]);
  return md.str();
}

// The sharp values beside the paper's.
std::string md_sharp_values(const SharpCtx& x) {
  const BoxSummary& b = x.sum;
  std::ostringstream md;
  md << "\n## Sharp values beside the paper's\n\n| quantity | paper | sharp | paper / sharp "
        "|\n|---|---|---|---|\n";
  auto row = [&](const std::string& name, const Interval& paper, const Interval& sharp,
                 const std::string& ratio) {
    md << "| " << name << " | " << fmt_interval(paper) << " | " << fmt_interval(sharp) << " | "
       << ratio << " |\n";
  };
  row("phi_lower (inf of phi_dagger)", b.k_pl, b.k_pds, fmt_ratio(b.r_pl, Interval(1.0)));
  row("width factor m = varpi / varpi_dagger", Interval(1.0), x.k_mf,
      fmt_ratio(Interval(1.0), x.k_mf));
  row("varpi_dagger (transition width)", b.k_vd, x.k_vs, x.box ? "-" : fmt_ratio(b.k_vd, x.k_vs));
  row("cut factor c (x >= c phi_lower)", Interval(0.5), x.k_cf, fmt_ratio(Interval(0.5), x.k_cf));
  row("fprime_bound_paper (sup abs(f'))", b.k_fpb, b.k_fps, fmt_ratio(b.r_fp, Interval(1.0)));
  md << "\n";
  if (x.box) {
    md << "Over the box phi_lower, phi_dagger(ybar), varpi_dagger, fprime_bound_paper and the "
          "sharp sup abs(f') are hulls over the pieces (ranges), with their ratios enclosed piece "
          "by piece; the sharp m and width are their inf over the box (the worst case), the sharp "
          "c its sup.\n\n";
  }
  return md.str();
}

}  // namespace

std::vector<ClaimDecl> sharpness_claim_decls() {
  return declarations(sharpness_rules());
}

Certificate certify_sharpness(const Scenario& s, const SharpnessOptions& o) {
  validate_sharpness_options(o);
  SharpCtx x = sharpness_context(s, o);
  Certificate c;
  c.proof = "sharpness";
  c.scenario = s;
  c.constants = sharpness_constants(x);
  c.extra["pieces"] = pieces_json(x);
  c.claims = run_claims(sharpness_rules(), x);
  c.claims[0].seconds += x.m_seconds;  // the brackets' time, reported as the claims'
  c.claims[1].seconds += x.c_seconds;
  add_findings(c, x);
  add_sweeps(c, x);
  c.markdown_extra = md_brackets(x) + md_sharp_values(x);
  return c;
}

void write_sharpness(const Certificate& c, const std::filesystem::path& dir) {
  Certificate out = c;
  const nlohmann::json sm = c.extra.value("sweep_m", nlohmann::json::array());
  const nlohmann::json sc = c.extra.value("sweep_c", nlohmann::json::array());
  if (!sm.empty() || !sc.empty()) {
    auto data = [&](const nlohmann::json& rows, const std::string& name, const std::string& knob) {
      std::ostringstream d;
      d.precision(17);
      d << "# " << knob << " sup_digamma_lo sup_digamma_hi (at the centre of the box)\n";
      for (const auto& r : rows) {
        d << r[0].get<double>() << " " << r[1].get<double>() << " " << r[2].get<double>() << "\n";
      }
      write_file_atomic(dir / name, d.str());
    };
    data(sm, "sharpness-m.dat", "m");
    data(sc, "sharpness-c.dat", "c");
    const std::string script =
        "set terminal pngcairo size 900,900 noenhanced\n"
        "set output 'sharpness.png'\n"
        "set multiplot layout 2,1\n"
        "set title 'sup digamma over the danger region against the transition width "
        "varpi = m varpi_dagger (c = 1/2)'\n"
        "set xlabel 'm'\nset ylabel 'sup digamma'\nset key top left\n"
        "set xzeroaxis lt -1\n"
        "set arrow 1 from 1, graph 0 to 1, graph 1 nohead dt 2\n"
        "plot 'sharpness-m.dat' u 1:3 w lp pt 7 ps 0.6 t 'proved upper bound', '' u 1:2 w l dt 3 "
        "t 'attained'\n"
        "unset arrow 1\n"
        "set title 'sup digamma against the cut x >= c phi_lower (m = 1)'\n"
        "set xlabel 'c'\n"
        "set arrow 2 from 0.5, graph 0 to 0.5, graph 1 nohead dt 2\n"
        "plot 'sharpness-c.dat' u 1:3 w lp pt 7 ps 0.6 t 'proved upper bound', '' u 1:2 w l dt 3 "
        "t 'attained'\n"
        "unset multiplot\n";
    write_file_atomic(dir / "sharpness.gp", script);
    const FigureOutcome fig = run_gnuplot(dir, "sharpness.gp", "sharpness.png");
    out.markdown_extra +=
        "## Figure\n\n" +
        (fig.drawn ? std::string("![sup digamma against m and c](sharpness.png)\n\n")
                   : "Not drawn: " + fig.note + "\n\n") +
        "At the centre of the parameter box; the dashed lines are the paper's m = 1 and c = 1/2. "
        "Data: `sharpness-m.dat`, `sharpness-c.dat`; script: `sharpness.gp`.\n\n";
  }
  write_certificate(out, dir);
}

}  // namespace ovm
