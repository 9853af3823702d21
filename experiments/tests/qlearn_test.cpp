// The intercept experiment (qlearn.hpp) on small configurations: determinism, the learned table, the
// FSA's independence from training, the route shift, and the embedded example files.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mforge/cdlgen/frontend.hpp"
#include "mforge/experiments/qlearn.hpp"
#include "mforge/runtime/primitives.hpp"
#include "mforge/runtime/program.hpp"

namespace mforge::experiments {
namespace {

QlearnConfig smallConfig() {
  QlearnConfig c;
  c.episodes = 30;
  c.eval_every = 10;
  c.eval_runs = 12;
  c.seed = 5;
  return c;
}

TEST(QlearnExperiment, SameSeedSameBytesWhateverTheThreadCount) {
  QlearnConfig c = smallConfig();
  QlearnConfig threaded = c;
  threaded.jobs = 3;
  auto a = runQlearn(c);
  auto b = runQlearn(threaded);
  ASSERT_TRUE(a) << a.error().str();
  ASSERT_TRUE(b) << b.error().str();
  EXPECT_EQ(toCsv(qlearnTable(*a, c)), toCsv(qlearnTable(*b, c)));
  EXPECT_EQ(qlearnSvg(*a, c), qlearnSvg(*b, c));
  EXPECT_EQ(qlearnMarkdown(*a, c, "cmd"), qlearnMarkdown(*b, c, "cmd"));
  EXPECT_EQ(a->final_table.q, b->final_table.q);
}

TEST(QlearnExperiment, CurveShapeRatesAndLearnedTable) {
  QlearnConfig c = smallConfig();
  auto r = runQlearn(c);
  ASSERT_TRUE(r) << r.error().str();
  // Points before training and after every 10 episodes.
  ASSERT_EQ(r->curve.size(), 4u);
  for (std::size_t i = 0; i < r->curve.size(); ++i) {
    EXPECT_EQ(r->curve[i].episodes, static_cast<int>(10 * i));
    EXPECT_GE(r->curve[i].success, 0.0);
    EXPECT_LE(r->curve[i].success, 1.0);
    if (i > 0) {
      EXPECT_GE(r->curve[i].train_success, 0.0);
      EXPECT_LE(r->curve[i].train_success, 1.0);
    }
  }
  EXPECT_TRUE(std::isnan(r->curve[0].train_success));
  EXPECT_GE(r->handmade_success, 0.0);
  EXPECT_LE(r->handmade_success, 1.0);
  EXPECT_EQ(r->learned_success, r->curve.back().success);
  EXPECT_EQ(r->train_caught.size(), 30u);
  // Training changed the table, decayed the rates as the CDL says, and counted the runs.
  ASSERT_EQ(r->final_table.q.size(), r->initial_table.q.size());
  EXPECT_NE(r->final_table.q, r->initial_table.q);
  EXPECT_EQ(r->final_table.runs, 30);
  EXPECT_LT(r->final_table.epsilon, r->initial_table.epsilon);
  EXPECT_LT(r->final_table.alpha, r->initial_table.alpha);
  for (double v : r->final_table.q) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(qlearnTable(*r, c).rows.size(), r->curve.size());
  EXPECT_EQ(qlearnPolicyTable(*r).rows.size(), 16u);  // 4 running assemblages x 4 trigger patterns
  // The model-based table: estimated from the training episodes' transitions (one fewer than the
  // decisions of each episode), solved, and evaluated on the same episodes.
  EXPECT_GT(r->model_transitions, 30);
  EXPECT_GT(r->model_visited_pairs, 0);
  EXPECT_LE(r->model_visited_pairs, r->model_state_actions);
  EXPECT_EQ(r->model_state_actions, static_cast<std::int64_t>(r->final_table.states) * r->final_table.actions);
  EXPECT_GE(r->model_success, 0.0);
  EXPECT_LE(r->model_success, 1.0);
  ASSERT_EQ(r->model_table.q.size(), r->final_table.q.size());
  EXPECT_NE(r->model_table.q, r->initial_table.q);
  for (double v : r->model_table.q) EXPECT_TRUE(std::isfinite(v));
}

TEST(QlearnExperiment, NoModelBasedTableWithADiscountOfOne) {
  // A discount of 1 cannot be solved: no model-based result, and the rest of the experiment runs.
  QlearnConfig c = smallConfig();
  c.gamma = 1.0;
  auto r = runQlearn(c);
  ASSERT_TRUE(r) << r.error().str();
  EXPECT_TRUE(std::isnan(r->model_success));
  EXPECT_TRUE(r->model_table.q.empty());
}

TEST(QlearnExperiment, FsaIsIndependentOfTraining) {
  QlearnConfig c = smallConfig();
  QlearnConfig longer = c;
  longer.episodes = 50;
  longer.seed = c.seed;
  auto a = runQlearn(c);
  auto b = runQlearn(longer);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->handmade_caught, b->handmade_caught);
  EXPECT_EQ(a->handmade_success, b->handmade_success);
  // The first evaluation uses the untrained table, which does not depend on the number of episodes.
  EXPECT_EQ(a->curve.front().success, b->curve.front().success);
  // ...and the evaluation does not change the trained table: 30 episodes of `longer` equal `a`'s.
  EXPECT_EQ(a->curve[3].success, b->curve[3].success);
}

TEST(QlearnExperiment, EpisodesVaryBySeedWithinTheStartBox) {
  QlearnConfig c = smallConfig();
  QlearnEpisode e1 = qlearnEpisode(1, c), e2 = qlearnEpisode(2, c), e1b = qlearnEpisode(1, c);
  EXPECT_EQ(e1.start, e1b.start);
  EXPECT_EQ(e1.target_phase_m, e1b.target_phase_m);
  EXPECT_NE(e1.start, e2.start);
  for (std::uint64_t s = 1; s < 50; ++s) {
    QlearnEpisode e = qlearnEpisode(s, c);
    EXPECT_GE(e.start.x, c.start_x_lo);
    EXPECT_LE(e.start.x, c.start_x_hi);
    EXPECT_GE(e.start.y, c.start_y_lo);
    EXPECT_LE(e.start.y, c.start_y_hi);
    EXPECT_GE(e.target_phase_m, 0.0);
    EXPECT_LT(e.target_phase_m, 1.0);
  }
}

TEST(QlearnExperiment, ShiftedRouteIsTheSameMotionLater) {
  sim::MovingObject m;
  m.speed = 0.5;
  m.mode = sim::PathMode::kBounce;
  m.waypoints = {{0, 40}, {100, 40}};
  for (double offset : {0.0, 30.0, 130.0, 250.0}) {
    sim::MovingObject s = shiftedRoute(m, offset);
    EXPECT_EQ(s.mode, sim::PathMode::kLoop);
    for (double t : {0.0, 10.0, 77.0, 333.0, 1000.0}) {
      sim::Vec2 want = sim::positionAt(m, t + offset / m.speed), got = sim::positionAt(s, t);
      EXPECT_NEAR(got.x, want.x, 1e-9) << "offset " << offset << " t " << t;
      EXPECT_NEAR(got.y, want.y, 1e-9) << "offset " << offset << " t " << t;
    }
  }
}

TEST(QlearnExperiment, BadConfigIsAUsageError) {
  QlearnConfig c = smallConfig();
  c.eval_runs = 0;
  auto r = runQlearn(c);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kUsage);
  c = smallConfig();
  c.start_x_lo = 50;
  c.start_x_hi = 10;
  EXPECT_FALSE(runQlearn(c));
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(QlearnExperiment, EmbeddedFilesAreTheExamples) {
  const std::string dir = std::string(MFORGE_SOURCE_DIR) + "/examples/intercept/";
  EXPECT_EQ(interceptWorldText(), readText(dir + "intercept.ovl"));
  EXPECT_EQ(interceptQlearnMissionText(), readText(dir + "intercept_qlearn.cdl"));
  EXPECT_EQ(interceptFsaMissionText(), readText(dir + "intercept_fsa.cdl"));
  auto q = cdl::loadMissionText(interceptQlearnMissionText(), "q");
  ASSERT_TRUE(q) << q.error().str();
  EXPECT_EQ(q->mission.robots.size(), 1u);
}

// The Intercept assemblage beats MoveTo when both are the FSA's chase (the target is twice as fast):
// the point of the lead. Same evaluation episodes for both.
TEST(QlearnExperiment, LeadingBeatsPursuitInTheFsa) {
  QlearnConfig c = smallConfig();
  c.eval_runs = 60;
  std::string text = interceptFsaMissionText();
  auto pursue = cdl::loadMissionText(text, "pursue");
  ASSERT_TRUE(pursue) << pursue.error().str();
  const std::string from = "MoveTo]", to = "Intercept]";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  auto lead = cdl::loadMissionText(text, "lead");
  ASSERT_TRUE(lead) << lead.error().str();
  auto sp = qlearnEvaluate(pursue->mission, c);
  auto sl = qlearnEvaluate(lead->mission, c);
  ASSERT_TRUE(sp && sl);
  EXPECT_GT(*sl, *sp);
}

// ---- the runtime's INTERCEPT primitive (runtime/include/mforge/runtime/primitives.hpp) ----------

namespace rt = mforge::runtime;

TEST(InterceptPrimitive, LeadTimeMeetsTheTarget) {
  const double s = 0.25;
  // Robot ahead of a faster target, near its path; head-on; slower target crossing.
  for (auto [d, v] : {std::pair{rt::Vec2(-20, 2), rt::Vec2(0.5, 0)}, std::pair{rt::Vec2(10, 0), rt::Vec2(-0.5, 0)},
                      std::pair{rt::Vec2(5, 8), rt::Vec2(0, -0.1)}}) {
    const double tau = rt::prim::interceptLeadTime(d, v, s, 1000.0);
    ASSERT_GT(tau, 0.0);
    EXPECT_NEAR(rt::norm(d + v * tau), s * tau, 1e-9) << d.x << "," << d.y;
    // The earliest meeting: no earlier τ' has the robot there first.
    EXPECT_GT(rt::norm(d + v * (0.9 * tau)), s * 0.9 * tau);
  }
  // A stationary target: the time to drive there.
  EXPECT_NEAR(rt::prim::interceptLeadTime(rt::Vec2(3, 4), rt::Vec2(), s, 1000.0), 20.0, 1e-12);
  // A faster target moving away cannot be met: lead by |d| / s, clipped to max_lead.
  EXPECT_NEAR(rt::prim::interceptLeadTime(rt::Vec2(0, 10), rt::Vec2(0.5, 0), s, 1000.0), 40.0, 1e-12);
  EXPECT_EQ(rt::prim::interceptLeadTime(rt::Vec2(0, 10), rt::Vec2(0.5, 0), s, 25.0), 25.0);
}

TEST(InterceptPrimitive, TheExampleCompilesItsParameters) {
  auto q = cdl::loadMissionText(interceptQlearnMissionText(), "q");
  ASSERT_TRUE(q) << q.error().str();
  rt::Program prog;
  rt::LoadError err;
  ASSERT_TRUE(rt::compile(q->mission, 0, prog, err)) << err.message;
  int found = 0;
  for (const rt::SchemaNode& n : prog.schemas) {
    if (n.kind != rt::SchemaKind::kIntercept) continue;
    ++found;
    EXPECT_EQ(n.a, 60.0);          // %max_lead_time from the mission
    EXPECT_EQ(n.weight, 1.0);      // %intercept_gain's default
    EXPECT_EQ(n.classes, 1u << 1); // Enemy_Robots = red
  }
  EXPECT_EQ(found, 1);
  EXPECT_TRUE(prog.uses_objects);
  ASSERT_EQ(prog.qlearners.size(), 1u);
  EXPECT_EQ(prog.qlearners[0].num_actions, 4);
  EXPECT_EQ(prog.qlearners[0].num_states, 32);
}

TEST(InterceptPrimitive, EstimatesVelocityAndAimsAhead) {
  rt::prim::InterceptState st;
  const rt::Vec2 robot(0, 0);
  const double heading = 90.0;  // facing north: egocentric x = world north, y = world west
  auto ego = [&](rt::Vec2 world) { return rt::worldToEgo(world, robot, heading); };
  // First sight: no velocity yet, so straight at the centre.
  rt::Vec2 first = rt::prim::intercept(st, true, 7, ego(rt::Vec2(-20, 10)), robot, heading, 0.0, 0.25, 60.0);
  rt::Vec2 straight = rt::mlUnit(ego(rt::Vec2(-20, 10)));
  EXPECT_NEAR(first.x, straight.x, 1e-12);
  EXPECT_NEAR(first.y, straight.y, 1e-12);
  EXPECT_FALSE(st.has_velocity);
  // One second later the target moved 0.5 m east: the estimate is (0.5, 0) and the aim leads it.
  const rt::Vec2 p(-19.5, 10);
  rt::Vec2 out = rt::prim::intercept(st, true, 7, ego(p), robot, heading, 1.0, 0.25, 60.0);
  ASSERT_TRUE(st.has_velocity);
  EXPECT_NEAR(st.velocity.x, 0.5, 1e-9);
  EXPECT_NEAR(st.velocity.y, 0.0, 1e-9);
  const double tau = rt::prim::interceptLeadTime(p - robot, st.velocity, 0.25, 60.0);
  rt::Vec2 aim = rt::mlUnit(ego(p + st.velocity * tau));
  EXPECT_NEAR(out.x, aim.x, 1e-9);
  EXPECT_NEAR(out.y, aim.y, 1e-9);
  EXPECT_NEAR(rt::norm(out), 1.0, 1e-12);
  // A different object restarts the estimate.
  rt::prim::intercept(st, true, 8, ego(rt::Vec2(5, 5)), robot, heading, 2.0, 0.25, 60.0);
  EXPECT_FALSE(st.has_velocity);
  // A vanishing time step does not give a non-finite estimate.
  rt::prim::InterceptState tiny;
  rt::prim::intercept(tiny, true, 8, ego(rt::Vec2(5, 5)), robot, heading, 0.0, 0.25, 60.0);
  rt::Vec2 v = rt::prim::intercept(tiny, true, 8, ego(rt::Vec2(6, 5)), robot, heading, 1e-320, 0.25, 60.0);
  EXPECT_FALSE(tiny.has_velocity);
  EXPECT_TRUE(rt::isFinite(tiny.velocity));
  EXPECT_TRUE(rt::isFinite(v));
  // No target: zero.
  rt::Vec2 none = rt::prim::intercept(st, false, -1, rt::Vec2(), robot, heading, 3.0, 0.25, 60.0);
  EXPECT_EQ(none, rt::Vec2());
}

}  // namespace
}  // namespace mforge::experiments
