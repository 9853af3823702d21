// RRT-Connect in the plane with OMPL (planner.hpp): the only translation unit of mforge that
// includes OMPL. Determinism: OMPL's own generators are never used for sampling (the state space's
// sampler draws from a seeded PCG32), neighbours are found by a linear scan (OMPL's default GNAT
// picks random pivots), and the termination condition counts iterations instead of reading a clock.
#include <algorithm>
#include <limits>
#include <memory>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "mforge/plan/planner.hpp"
#include "mforge/runtime/rng.hpp"

namespace mforge::plan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using RealState = ob::RealVectorStateSpace::StateType;

// Uniform samples in the space's bounds from a seeded PCG32 (53-bit uniforms).
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), rng_(seed) {}

  void sampleUniform(ob::State* state) override {
    const ob::RealVectorBounds& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* s = state->as<RealState>();
    for (int i = 0; i < 2; ++i) s->values[i] = b.low[i] + (b.high[i] - b.low[i]) * uniform();
  }
  // In the box of half-width `distance` around `near`, clipped to the bounds.
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const ob::RealVectorBounds& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* s = state->as<RealState>();
    const auto* n = near->as<RealState>();
    for (int i = 0; i < 2; ++i) {
      const double lo = std::max(b.low[i], n->values[i] - distance), hi = std::min(b.high[i], n->values[i] + distance);
      s->values[i] = lo + (hi - lo) * uniform();
    }
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    sampleUniformNear(state, mean, 2.0 * std_dev);
  }

 private:
  double uniform() {
    const std::uint64_t a = rng_.next() >> 5, b = rng_.next() >> 6;
    return static_cast<double>((a << 26) | b) * 0x1.0p-53;
  }
  runtime::Pcg32 rng_;
};

}  // namespace

std::vector<sim::Vec2> rrtConnect(const FreeSpace& space, sim::Vec2 start, sim::Vec2 goal, const PlanOptions& options,
                                  int& iterations) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto plane = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  space.bounds(start, goal, bounds.low[0], bounds.high[0], bounds.low[1], bounds.high[1]);
  plane->setBounds(bounds);
  // Each sampler the planner asks for gets the next seed, in the order asked: the same every run.
  auto allocations = std::make_shared<std::uint64_t>(0);
  const std::uint64_t seed = options.seed;
  plane->setStateSamplerAllocator([allocations, seed](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed + 0x9e3779b97f4a7c15ULL * (*allocations)++);
  });

  auto si = std::make_shared<ob::SpaceInformation>(plane);
  si->setStateValidityChecker([&space](const ob::State* s) {
    const auto* r = s->as<RealState>();
    return space.free(sim::Vec2{r->values[0], r->values[1]});
  });
  si->setStateValidityCheckingResolution(std::min(1.0, space.resolution() / plane->getMaximumExtent()));
  si->setup();

  ob::ScopedState<ob::RealVectorStateSpace> from(plane), to(plane);
  from[0] = start.x;
  from[1] = start.y;
  to[0] = goal.x;
  to[1] = goal.y;
  auto problem = std::make_shared<ob::ProblemDefinition>(si);
  problem->setStartAndGoalStates(from, to);

  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setRange(options.range);
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
  planner->setProblemDefinition(problem);
  planner->setup();

  int count = 0;
  const int budget = options.max_iterations, tenth = std::max(1, budget / 10);
  const ob::PlannerStatus status = planner->solve(ob::PlannerTerminationCondition([&count, budget, tenth, &options] {
    ++count;
    if (options.progress && count <= budget && (count % tenth == 0 || count == budget)) options.progress(count, budget);
    return count > budget;
  }));
  iterations = std::min(count, budget);
  std::vector<sim::Vec2> path;
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return path;
  const auto* geometric = problem->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < geometric->getStateCount(); ++i) {
    const auto* r = geometric->getState(i)->as<RealState>();
    path.push_back(sim::Vec2{r->values[0], r->values[1]});
  }
  return path;
}

}  // namespace mforge::plan
