// Pinocchio's RNEA (the bias, q̈ = 0), CRBA and ABA per call on a URDF arm, with the states
// and the output format of Brazo's `examples/bench_dynamics.rs` (scripts/bench_dynamics.sh
// builds and runs both): `arm algorithm ns_per_call checksum`, best of 7 rounds of N calls.
// Usage: bench_dynamics NAME FILE.urdf CALLS [JOINT_TO_LOCK ...] (locked joints at 0).
// Also `C(q, q̇)` (computeCoriolisMatrix) per call and, for the Panda, the closed loop of
// assets/bench/panda_pd_gravity_100k_steps.toml: PD + gravity, RK4 at h = 5e-4, 100,000
// steps, each stage `g` (computeGeneralizedGravity) and ABA: `panda rk4_pd_gravity_step
// ns_per_step q1_final`.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

namespace pin = pinocchio;

template <class F>
static void report(const char *arm, const char *algo, long calls, F f) {
  double best = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (int round = 0; round < 7; ++round) {
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < calls; ++k) {
      sum = f();
      asm volatile("" : : "g"(&sum) : "memory");
    }
    auto t1 = std::chrono::steady_clock::now();
    double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / calls;
    if (ns < best) best = ns;
  }
  std::printf("%s %s %.1f %.12e\n", arm, algo, best, sum);
}

// The closed loop of assets/bench/panda_pd_gravity_100k_steps.toml, best of 3 runs.
static void closed_loop(const pin::Model &model, pin::Data &data) {
  const int n = 7;
  const long steps = 100000;
  const double h = 5e-4, kp = 200.0, kv = 30.0;
  const double q0[7] = {0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8};
  const double qd[7] = {0.2, -0.3, 0.2, -1.8, 0.2, 1.7, 1.0};
  Eigen::VectorXd goal(n);
  for (int i = 0; i < n; ++i) goal[i] = qd[i];
  auto accel = [&](const Eigen::VectorXd &q, const Eigen::VectorXd &v) -> Eigen::VectorXd {
    Eigen::VectorXd tau = kp * (goal - q) - kv * v + pin::computeGeneralizedGravity(model, data, q);
    return pin::aba(model, data, q, v, tau);
  };
  double best = std::numeric_limits<double>::infinity(), q1 = 0.0;
  for (int round = 0; round < 3; ++round) {
    Eigen::VectorXd q(n), v = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) q[i] = q0[i];
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
      Eigen::VectorXd a1 = accel(q, v);
      Eigen::VectorXd q2 = q + 0.5 * h * v, v2 = v + 0.5 * h * a1;
      Eigen::VectorXd a2 = accel(q2, v2);
      Eigen::VectorXd q3 = q + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
      Eigen::VectorXd a3 = accel(q3, v3);
      Eigen::VectorXd q4 = q + h * v3, v4 = v + h * a3;
      Eigen::VectorXd a4 = accel(q4, v4);
      q += h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
      v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
    auto t1 = std::chrono::steady_clock::now();
    double ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / steps;
    if (ns < best) best = ns;
    q1 = q[0];
  }
  std::printf("panda rk4_pd_gravity_step %.1f %.12e\n", best, q1);
}

int main(int argc, char **argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s NAME FILE.urdf CALLS [JOINT_TO_LOCK ...]\n", argv[0]);
    return 2;
  }
  const char *arm = argv[1];
  long calls = std::atol(argv[3]);
  pin::Model full;
  pin::urdf::buildModel(argv[2], full);
  std::vector<pin::JointIndex> lock;
  for (int i = 4; i < argc; ++i) lock.push_back(full.getJointId(argv[i]));
  pin::Model model = lock.empty() ? full : pin::buildReducedModel(full, lock, pin::neutral(full));
  pin::Data data(model);
  const int n = model.nv;
  Eigen::VectorXd q(model.nq), dq(n), tau(n), zero = Eigen::VectorXd::Zero(n);
  // The states of examples/bench_dynamics.rs (revolute joints: nq = nv here).
  for (int i = 0; i < n; ++i) {
    q[i] = 0.3 + 0.1 * i;
    dq[i] = 0.5 - 0.2 * i;
    tau[i] = 1.0 + 0.5 * i;
  }
  if (model.nq != n) {
    std::fprintf(stderr, "%s: nq %d != nv %d (continuous joints): not benchmarked\n", arm,
                 model.nq, n);
    return 1;
  }
  report(arm, "rnea", calls, [&] { return pin::rnea(model, data, q, dq, zero).sum(); });
  report(arm, "crba", calls, [&] {
    pin::crba(model, data, q);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    return data.M.sum();
  });
  report(arm, "aba", calls, [&] { return pin::aba(model, data, q, dq, tau).sum(); });
  report(arm, "coriolis", calls,
         [&] { return pin::computeCoriolisMatrix(model, data, q, dq).sum(); });
  if (std::string(arm) == "panda" && n == 7) closed_loop(model, data);
  return 0;
}
