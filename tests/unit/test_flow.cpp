// The flow certificate (flow.hpp): a floating-point reference trajectory (Boost.Odeint,
// Runge-Kutta-Fehlberg 7(8) at tolerance 1e-15, on the model's B instantiated on double) lies
// inside the enclosures; min_gap encloses the reference's minimum; wrong capture sets and wrong
// gaps are refused; a box of initial data covers its corner and centre trajectories; bad
// options exit 2 with nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ovm/certificates/flow.hpp"
#include "ovm/model/flow_model.hpp"
#include "ovm/model/model.hpp"
#include "ovm/provers/odeint_reference.hpp"
#include "ovm/provers/prover.hpp"
#include "run_command.hpp"

namespace {

using ovm::Interval;
namespace ode = ovm::ode;
namespace fs = std::filesystem;

ovm::Params<Interval> point(double x0, double y0) {
  return ovm::make_params<Interval>(1.0, 1.0, 1.0, 1.0, x0, y0);
}

// The reference from (x0, y0) at three times of every step of `pc`, checked against the step's
// (x, y) enclosure, and at the step end against the end box (up to the reference's own error).
// Returns the smallest x the reference visits.
double check_reference(const ovm::FlowPiece& pc, double x0, double y0, double end_tol) {
  const ovm::Params<double> pd = ovm::make_params(1.0, 1.0, 1.0, 1.0, x0, y0);
  std::vector<double> times;
  for (const auto& st : pc.steps) {
    const double a = st.t.lo(), b = st.t.hi();
    for (double f : {0.25, 0.5, 0.75, 1.0}) times.push_back(a + f * (b - a));
  }
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {x0, y0}, 0.0, times);
  double min_x = x0;
  for (std::size_t i = 0; i < pc.steps.size(); ++i) {
    const ode::Box<2> over = pc.xy(pc.steps[i].enclosure);
    const ode::Box<2> end = pc.xy(pc.steps[i].end);
    for (int j = 0; j < 4; ++j) {
      const auto& x = ref[4 * i + j].x;
      min_x = std::fmin(min_x, x[0]);
      EXPECT_TRUE(over[0].contains(x[0]) && over[1].contains(x[1]))
          << "step " << i << " at t = " << ref[4 * i + j].t << ": (" << x[0] << ", " << x[1]
          << ") outside " << ode::format_box<2>(over);
    }
    const auto& x = ref[4 * i + 3].x;
    EXPECT_TRUE((end[0] + Interval(-end_tol, end_tol)).contains(x[0]) &&
                (end[1] + Interval(-end_tol, end_tol)).contains(x[1]))
        << "step " << i << " end: (" << x[0] << ", " << x[1] << ") vs " << ode::format_box<2>(end);
  }
  return min_x;
}

struct Start {
  double x0, y0, end_tol;
  ovm::FlowCoordinates coordinates;
};

TEST(Flow, ReferenceTrajectoryInsideEnclosuresAndMinGap) {
  // The default start, one entering the boundary region x < x_-/2, and a near collision in
  // both coordinates.
  for (const Start& s : {Start{1.0, -1.0, 1e-11, ovm::FlowCoordinates::xy},
                         Start{1.0, -3.0, 1e-11, ovm::FlowCoordinates::xy},
                         Start{0.1, -10.0, 1e-9, ovm::FlowCoordinates::xy},
                         Start{0.1, -10.0, 1e-9, ovm::FlowCoordinates::xU}}) {
    const auto p = point(s.x0, s.y0);
    ovm::FlowOptions o;
    o.coordinates = s.coordinates;
    const ovm::FlowEnclosure e = ovm::enclose_flow(p, o);
    ASSERT_TRUE(e.captured) << e.diagnostic;
    ASSERT_EQ(e.pieces.size(), 1u);
    const ovm::FlowPiece& pc = e.pieces.front();
    EXPECT_EQ(pc.coordinates, s.coordinates);
    const double ref_min = check_reference(pc, s.x0, s.y0, s.end_tol);
    const ovm::MinGap g = ovm::certify_min_gap(e, o);
    // The reference samples the trajectory: its minimum is above the proved lower bound and,
    // sampled near the minimiser, close to the attained upper bound.
    EXPECT_GE(ref_min + s.end_tol, g.value.lo()) << s.x0 << " " << s.y0;
    EXPECT_LT(g.value.width(), 1e-9);
    EXPECT_GT(g.value.lo(), 0.0);
    EXPECT_TRUE(g.t_range.contains(g.t_at));
    // The end of the enclosure lies in the proved capture set.
    const ode::Box<2> end = pc.xy(pc.steps.back().end);
    EXPECT_TRUE(pc.capture.contains(p, end[0], end[1]));
  }
}

// Each step's Taylor form (the basis of min_gap and of the entry velocity) contains the
// reference trajectory. Low order and a loose tolerance make the remainder term large, so a
// remainder with the wrong power of s cannot hide below the reference's error.
TEST(Flow, StepTaylorFormsContainTheReference) {
  ovm::FlowOptions o;
  o.ode.order = 4;
  o.ode.tol = 1e-7;
  const ovm::FlowEnclosure e = ovm::enclose_flow(point(1.0, -1.0), o);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  const ovm::FlowPiece& pc = e.pieces.front();
  const ovm::Params<double> pd = ovm::make_params(1.0, 1.0, 1.0, 1.0, 1.0, -1.0);
  const std::size_t steps = std::min<std::size_t>(pc.steps.size(), 40);
  std::vector<double> times;
  for (std::size_t j = 0; j < steps; ++j) {
    const double a = pc.steps[j].t.lo(), b = pc.steps[j].t.hi();
    for (double f : {0.3, 0.6, 0.9}) times.push_back(a + f * (b - a));
  }
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {1.0, -1.0}, 0.0, times);
  double largest_remainder = 0;
  for (std::size_t j = 0; j < steps; ++j) {
    const ovm::StepTaylorForm f = ovm::step_taylor_form(pc, j, o);
    for (int k = 0; k < 3; ++k) {
      const auto& r = ref[3 * j + k];
      const Interval s = Interval(r.t) - Interval(f.t0);
      const ode::Box<2> z = pc.xy(f.at(s));
      EXPECT_TRUE(z[0].contains(r.x[0]) && z[1].contains(r.x[1]))
          << "step " << j << " at t = " << r.t << ": (" << r.x[0] << ", " << r.x[1] << ") outside "
          << ode::format_box<2>(z);
      EXPECT_LE(f.lower(0, s), r.x[0]) << "step " << j;
      largest_remainder = std::fmax(largest_remainder, (f.r[0] * s).mag());
    }
  }
  EXPECT_GT(largest_remainder, 1e-9);  // the test is sensitive to the remainder term
}

TEST(Flow, MinGapAgreesWithADenseReference) {
  const auto p = point(1.0, -1.0);
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured);
  const ovm::MinGap g = ovm::certify_min_gap(e);
  const ovm::Params<double> pd = ovm::midpoint(p);
  std::vector<double> times;
  for (int i = 0; i <= 4000; ++i) times.push_back(g.t_range.lo() - 0.01 + 0.02 * i / 4000.0);
  const auto ref = ode::odeint_reference<2>([&](const auto& u) { return ovm::B(pd, u[0], u[1]); },
                                            {1.0, -1.0}, 0.0, times);
  double m = 1.0;
  for (const auto& r : ref) m = std::fmin(m, r.x[0]);
  EXPECT_GE(m, g.value.lo() - 1e-12);
  EXPECT_LE(m, g.value.hi() + 1e-12);
  // A claimed gap above the certified one is refused; one below it is proved.
  EXPECT_EQ(ovm::verdict_le(Interval(g.value.hi() + 1e-9), g.value), ovm::Verdict::refuted);
  EXPECT_EQ(ovm::verdict_le(Interval(g.value.lo() - 1e-9), g.value), ovm::Verdict::proved);
}

TEST(Flow, CaptureSetProofRefusesSetsThatAreNotInvariant) {
  const auto p = point(1.0, -1.0);
  const ovm::CaptureSet S = ovm::capture_set(p);
  ASSERT_TRUE(S.proved) << S.why;
  EXPECT_TRUE(ovm::verify_capture_set(p, S.kappa, S.xa, S.xb, S.level).proved);
  // A level above the sides' minimum of W: the sublevel set leaks through the side.
  const double side = ovm::lyapunov_W_min_over_y(p, S.kappa, Interval(S.xa)).hi();
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, S.xa, S.xb, side * 1.01).proved);
  // A cross term too strong: -dW/dt is indefinite at the equilibrium.
  EXPECT_FALSE(ovm::verify_capture_set(p, 2.0, S.xa, S.xb, S.level * 1e-3).proved);
  // A strip reaching to tiny x, where beta/x^2 makes the form indefinite.
  const Interval xi = ovm::x_inf(p);
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, 0.01, S.xb, 1e-3).proved);
  EXPECT_FALSE(ovm::verify_capture_set(p, S.kappa, xi.hi() + 0.1, S.xb, S.level).proved);
  // Along the flow W really decreases on the proved set: dW/dt = grad W . B < 0 at points.
  const ovm::Params<double> pd = ovm::midpoint(p);
  for (double x : {S.x_range.lo() + 0.01, xi.mid() + 0.3, S.x_range.hi() - 0.01}) {
    for (double y : {-0.5, 0.3}) {
      using J = ovm::Jet<double>;
      const auto b = ovm::B(pd, x, y);
      const double wx = ovm::lyapunov_W(pd, S.kappa, J::variable(x, 1), J(y))[1];
      const double wy = ovm::lyapunov_W(pd, S.kappa, J(x), J::variable(y, 1))[1];
      EXPECT_LT(wx * b[0] + wy * b[1], 0.0) << x << " " << y;
    }
  }
}

TEST(Flow, BoxOfInitialDataContainsCornerAndCentreTrajectories) {
  auto p = point(1.0, -1.0);
  p.x0 = Interval(0.9, 1.0);
  p.y0 = Interval(-1.1, -1.0);
  const ovm::FlowEnclosure e = ovm::enclose_flow(p);
  ASSERT_TRUE(e.captured) << e.diagnostic;
  const ovm::MinGap g = ovm::certify_min_gap(e);
  for (double x0 : {0.9, 0.95, 1.0}) {
    for (double y0 : {-1.1, -1.05, -1.0}) {
      if ((x0 == 0.95) != (y0 == -1.05)) continue;  // the corners and the centre
      int covering = 0;
      for (const ovm::FlowPiece& pc : e.pieces) {
        if (!(pc.p.x0.contains(x0) && pc.p.y0.contains(y0))) continue;
        ++covering;
        const double m = check_reference(pc, x0, y0, 0.0);
        EXPECT_GE(m, g.value.lo());
      }
      EXPECT_GE(covering, 1) << x0 << " " << y0;
    }
  }
}

TEST(Flow, CertificateProvesTheDefaultScenario) {
  const ovm::Certificate c = ovm::certify_flow(ovm::default_scenario());
  EXPECT_EQ(c.verdict(), ovm::Verdict::proved);
  for (const char* id : {"T:absorbing", "P:decreasing", "L:collision", "L:upperinvariant",
                         "L:upperdriftright", "L:bottombox", "L:yinc", "L:collision_avoid"}) {
    bool found = false;
    for (const auto& cl : c.claims) found = found || cl.id == id;
    EXPECT_TRUE(found) << id;
  }
  ASSERT_NE(c.constant("min_gap"), nullptr);
  ASSERT_NE(c.constant("pathwise_floor"), nullptr);
  EXPECT_LE(c.constant("pathwise_floor")->value.hi(), c.constant("min_gap")->value.lo());
}

TEST(Flow, BoundaryRegionLemmaIsQuantifiedWhereTheTrajectoryEntersIt) {
  ovm::Scenario s = ovm::default_scenario();
  s.y0 = {"-3", "-3"};
  const ovm::Certificate c = ovm::certify_flow(s);
  const ovm::Constant* bound = c.constant("collision_avoid_bound");
  const ovm::Constant* gap = c.constant("min_gap");
  ASSERT_NE(bound, nullptr);
  ASSERT_NE(gap, nullptr);
  EXPECT_GT(bound->value.lo(), 0.0);
  EXPECT_LT(bound->value.hi(), gap->value.lo());  // the paper's bound holds, loosely
  EXPECT_LT(gap->value.lo(), 0.5);                // it does enter x < x_-/2 = 0.5
}

// --------------------------------------------------------------------- the executable
class FlowCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ovm-flow-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string exe() const { return (fs::path(OVM_BINARY_DIR) / "certify-flow").string(); }
  std::string scenario(const nlohmann::json& j) const {
    const fs::path f = dir_ / "s.json";
    std::ofstream(f) << j.dump();
    return f.string();
  }
  fs::path dir_;
};

TEST_F(FlowCli, BadOptionsAndBoxesExitTwoWithNothingWritten) {
  const nlohmann::json ok = {{"name", "t"}, {"alpha", "1"}, {"beta", "1"}, {"d", "1"},
                             {"v0", "1"},   {"x0", "1"},    {"y0", "-1"}};
  const std::string good = scenario(ok);
  const fs::path out = dir_ / "out";
  for (const std::string& args : {std::string("--coordinates polar"), std::string("--t-max -1"),
                                  std::string("--max-pieces 0"), std::string("--order 99"),
                                  std::string("--tol 0"), std::string("--max-seconds 0")}) {
    const auto r =
        testing_support::run(exe() + " --scenario " + good + " --out " + out.string() + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"x0", {"-0.1", "1"}}, {"x0", {"1", "0.5"}}, {"y0", {"-1", "x"}}, {"x0", {"0", "1"}}}) {
    nlohmann::json j = ok;
    j[key] = value;
    const auto r =
        testing_support::run(exe() + " --scenario " + scenario(j) + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << j.dump() << "\n" << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << j.dump();
  }
}

TEST_F(FlowCli, WritesTheCertificateAndItsFigureData) {
  const fs::path out = dir_ / "out";
  const auto r = testing_support::run(exe() + " --scenario " + OVM_SOURCE_DIR +
                                      "/scenarios/default.json --out " + out.string() + " -q");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* f : {"flow.json", "flow.md", "flow.gp", "flow-enclosures.dat"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out / "flow.json"));
  EXPECT_EQ(j["verdict"], "proved");
  EXPECT_FALSE(j["extra"].contains("figure"));
}

}  // namespace

namespace {

// A valid input that cannot be decided in the budget ends inconclusive with its reason.
TEST(Flow, SpentTimeBudgetIsInconclusiveWithAReason) {
  ovm::Scenario s = ovm::default_scenario();
  s.x0 = {"0.01", "0.01"};
  s.y0 = {"-3", "-3"};
  ovm::FlowOptions o;
  o.max_seconds = 0.05;
  const ovm::Certificate c = ovm::certify_flow(s, o);
  EXPECT_EQ(c.verdict(), ovm::Verdict::inconclusive);
  EXPECT_EQ(c.claims.front().verdict, ovm::Verdict::inconclusive);
  EXPECT_NE(c.claims.front().statement.find("time budget"), std::string::npos)
      << c.claims.front().statement;
}

}  // namespace
