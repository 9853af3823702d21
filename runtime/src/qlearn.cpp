// The QLEARN coordinator's arithmetic (qlearn.hpp).
#include "mforge/runtime/qlearn.hpp"

namespace mforge::runtime {

double qReward(const QReinforcer* reinforcers, int n, int state, int action) {
  double r = 0.0;
  for (int i = 0; i < n; ++i) {
    const QReinforcer& e = reinforcers[i];
    if ((e.state == kQAny || e.state == state) && (e.action == kQAny || e.action == action)) r += e.value;
  }
  return r;
}

int qGreedy(const double* row, int actions) {
  int best = 0;
  for (int a = 1; a < actions; ++a)
    if (row[a] > row[best]) best = a;
  return best;
}

double qMax(const double* row, int actions) { return row[qGreedy(row, actions)]; }

void qWatkinsUpdate(double* q, int actions, int s, int a, double r, int s_next, double alpha, double gamma) {
  double& cell = q[s * actions + a];
  double target = r + gamma * qMax(q + s_next * actions, actions);
  cell += alpha * (target - cell);
}

double qUniform01(Pcg32& rng) {
  std::uint64_t hi = rng.next() >> 5;  // 27 bits
  std::uint64_t lo = rng.next() >> 6;  // 26 bits
  return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
}

int qChoose(const double* row, int actions, double epsilon, Pcg32& rng) {
  if (qUniform01(rng) < epsilon) return static_cast<int>(rng.next() % static_cast<std::uint32_t>(actions));
  return qGreedy(row, actions);
}

void qInitTable(double* q, int n, Pcg32& rng) {
  for (int i = 0; i < n; ++i) q[i] = 1.0 + qUniform01(rng);
}

}  // namespace mforge::runtime
