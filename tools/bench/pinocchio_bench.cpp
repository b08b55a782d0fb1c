// Side-by-side benchmark of the hydroarm 7-DOF arm in Pinocchio (issue 8), and the generator of
// tools/bench/pinocchio_reference.json (the independent cross-check of our dynamics).
//
// The arm is built programmatically from the same tables as model/src/params.rs (the source of
// truth; model/tests/pinocchio_reference.rs checks that the tables embedded in the reference JSON
// still equal Model::paper(), so a change there shows up as a failing test, not as silent drift).
//
// Modified (Craig) D-H: T(i-1,i) = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i).
// Pinocchio's joint i has a fixed placement in its parent followed by a rotation about its local
// Z. RotZ(q) and TransZ(d) commute, so
//     placement_i = RotX(alpha_{i-1}) TransX(a_{i-1}) TransZ(d_i),  joint_i = JointModelRZ
// makes Pinocchio's joint frame i coincide with D-H frame {i}. Link inertia: mass, CoM in {i},
// inertia about the CoM with axes parallel to {i} (products as printed, positive) — exactly
// Pinocchio's Inertia(mass, lever, I_com). Gravity 9.8 m/s^2 along -Z0.
//
// Usage:
//   pinocchio_bench                 timings, one JSON object per line on stdout
//   pinocchio_bench --reference     the reference values (pretty JSON) on stdout
// Env: BENCH_VARIANT (a label copied into the timing lines), BENCH_REPEATS (default 51),
//      BENCH_TARGET_MS (time per repeat, default 10), BENCH_ONLY / BENCH_CALLS (see run_timings).
//
// Build (see run.sh): g++ -std=c++17 -O3 -DNDEBUG (no -march=native: our Rust code is compiled
// for the default x86-64 target, so both sides use the same baseline ISA).

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr int kN = 7;
constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.8;  // m/s^2 along -Z0

struct DhRow {
  double alpha_prev_deg, a_prev_m, d_m;
};
// Table 1 with SPEC.md signs (params.rs: paper_dh).
const DhRow kDh[kN] = {
    {0.0, 0.0, 0.143},   {-90.0, 0.270, 0.0}, {0.0, 0.870, 0.0},   {0.0, 1.787, 0.0},
    {0.0, 1.020, 0.0},   {90.0, 0.210, 0.130}, {90.0, 0.0, 0.760},
};

struct Link {
  double mass;            // kg
  double com[3];          // m, in frame {i}
  double xx, yy, zz, xy, xz, yz;  // kg m^2, about the CoM, axes parallel to {i}
};
// Appendix A, Table A1 (params.rs: paper_links).
const Link kLinks[kN] = {
    {158.026, {0.037, 0.000, 0.070}, 10.000, 12.755, 7.157, 0.001, 0.788, 0.010},
    {60.595, {0.132, 0.542, 0.001}, 4.984, 2.182, 6.940, 1.266, 0.003, 0.007},
    {84.995, {0.884, 0.114, 0.000}, 1.679, 17.312, 18.492, 0.804, 0.011, 0.004},
    {68.303, {0.332, 0.017, 0.002}, 2.076, 8.495, 10.322, 0.050, 0.009, 0.001},
    {44.202, {0.062, 0.187, 0.061}, 1.690, 2.428, 3.138, 0.961, 0.048, 0.209},
    {14.487, {0.058, 0.063, 0.028}, 0.271, 0.355, 0.426, 0.125, 0.042, 0.025},
    {28.147, {0.000, 0.000, 0.175}, 0.645, 0.913, 0.783, 0.001, 0.002, 0.001},
};

// Table 2 position limits (rad), used to draw random benchmark states.
const double kQMin[kN] = {-3.14, -1.55, 0.69, -0.08, -0.24, 1.02, -3.14};
const double kQMax[kN] = {3.14, -0.87, 1.39, 1.13, 1.46, 2.41, 3.14};
const double kDqMax[kN] = {2.61, 2.61, 3.14, 3.14, 3.35, 3.35, 3.35};

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

Model build_arm() {
  Model model;
  pinocchio::JointIndex parent = 0;
  for (int i = 0; i < kN; ++i) {
    const DhRow& r = kDh[i];
    const double alpha = r.alpha_prev_deg * kPi / 180.0;
    const Eigen::Matrix3d rot_x = Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const pinocchio::SE3 rx(rot_x, Eigen::Vector3d::Zero());
    const pinocchio::SE3 tx(Eigen::Matrix3d::Identity(), Eigen::Vector3d(r.a_prev_m, 0.0, 0.0));
    const pinocchio::SE3 tz(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, r.d_m));
    const std::string name = "joint" + std::to_string(i + 1);
    parent = model.addJoint(parent, pinocchio::JointModelRZ(), rx * tx * tz, name);
    const Link& l = kLinks[i];
    Eigen::Matrix3d inertia;
    inertia << l.xx, l.xy, l.xz, l.xy, l.yy, l.yz, l.xz, l.yz, l.zz;
    model.appendBodyToJoint(
        parent, pinocchio::Inertia(l.mass, Eigen::Vector3d(l.com[0], l.com[1], l.com[2]), inertia),
        pinocchio::SE3::Identity());
  }
  model.gravity.linear(Eigen::Vector3d(0.0, 0.0, -kGravity));
  return model;
}

// Keep the optimiser from discarding a result (same idea as criterion's black_box).
template <typename T>
inline void do_not_optimize(const T& value) {
  asm volatile("" : : "r"(&value) : "memory");
}

struct State {
  VecX q, v, a;  // a doubles as tau for ABA
};

std::vector<State> random_states(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<State> states(count);
  for (State& s : states) {
    s.q.resize(kN);
    s.v.resize(kN);
    s.a.resize(kN);
    for (int j = 0; j < kN; ++j) {
      s.q[j] = kQMin[j] + 0.5 * (u(rng) + 1.0) * (kQMax[j] - kQMin[j]);
      s.v[j] = u(rng) * kDqMax[j];
      s.a[j] = u(rng) * 3.52;
    }
  }
  return states;
}

struct Timing {
  double median_ns, min_ns;
  long calls_per_repeat;
  int repeats;
};

// Median over `repeats` of the mean time per call over `calls` calls cycling through `states`.
template <typename F>
Timing time_per_call(const std::vector<State>& states, F&& f) {
  const int repeats = std::getenv("BENCH_REPEATS") ? std::atoi(std::getenv("BENCH_REPEATS")) : 51;
  const double target_ms = std::getenv("BENCH_TARGET_MS") ? std::atof(std::getenv("BENCH_TARGET_MS")) : 10.0;
  using clock = std::chrono::steady_clock;
  const size_t n = states.size();
  auto run = [&](long calls) {
    const auto t0 = clock::now();
    for (long k = 0; k < calls; ++k) f(states[static_cast<size_t>(k) % n]);
    const auto t1 = clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count();
  };
  // Warm up and calibrate the number of calls per repeat.
  long calls = 1000;
  double t = run(calls);
  while (t < 1e6 * target_ms / 4) {
    calls *= 2;
    t = run(calls);
  }
  calls = std::max<long>(1000, static_cast<long>(calls * (1e6 * target_ms) / t));
  std::vector<double> per_call;
  per_call.reserve(repeats);
  for (int r = 0; r < repeats; ++r) per_call.push_back(run(calls) / static_cast<double>(calls));
  std::sort(per_call.begin(), per_call.end());
  return Timing{per_call[per_call.size() / 2], per_call.front(), calls, repeats};
}

void print_timing(const char* algo, const char* compare_with, const Timing& t) {
  const char* variant = std::getenv("BENCH_VARIANT") ? std::getenv("BENCH_VARIANT") : "unlabelled";
  std::printf(
      "{\"lib\": \"pinocchio\", \"version\": \"%s\", \"variant\": \"%s\", \"algo\": \"%s\", "
      "\"ours\": \"%s\", \"ns_per_call_median\": %.2f, \"ns_per_call_min\": %.2f, "
      "\"calls_per_repeat\": %ld, \"repeats\": %d}\n",
      PINOCCHIO_VERSION, variant, algo, compare_with, t.median_ns, t.min_ns, t.calls_per_repeat,
      t.repeats);
  std::fflush(stdout);
}

// One non-inlined function per algorithm, so that the timed loop and callgrind see the same call
// boundary as our Rust functions (each a separate, non-inlined call across the crate boundary).
#define BENCH_FN __attribute__((noinline))
BENCH_FN void call_rnea(const Model& m, Data& d, const State& s) {
  do_not_optimize(pinocchio::rnea(m, d, s.q, s.v, s.a));
}
// Forward dynamics (ABA, Pinocchio's default LOCAL convention); s.a used as tau.
BENCH_FN void call_aba(const Model& m, Data& d, const State& s) {
  do_not_optimize(pinocchio::aba(m, d, s.q, s.v, s.a));
}
// Mass matrix (CRBA, default LOCAL convention; fills the upper triangle only).
BENCH_FN void call_crba(const Model& m, Data& d, const State& s) {
  do_not_optimize(pinocchio::crba(m, d, s.q));
}
// CRBA plus copying the strict upper triangle down: the full symmetric D(q) our API returns.
BENCH_FN void call_crba_symmetric(const Model& m, Data& d, const State& s) {
  pinocchio::crba(m, d, s.q);
  d.M.triangularView<Eigen::StrictlyLower>() = d.M.transpose().triangularView<Eigen::StrictlyLower>();
  do_not_optimize(d.M);
}
BENCH_FN void call_coriolis_matrix(const Model& m, Data& d, const State& s) {
  do_not_optimize(pinocchio::computeCoriolisMatrix(m, d, s.q, s.v));
}
BENCH_FN void call_gravity(const Model& m, Data& d, const State& s) {
  do_not_optimize(pinocchio::computeGeneralizedGravity(m, d, s.q));
}

struct Algo {
  const char* name;         // Pinocchio's algorithm
  const char* compare_with; // our function
  void (*fn)(const Model&, Data&, const State&);
};
const Algo kAlgos[] = {
    {"rnea", "inverse_dynamics", call_rnea},
    {"aba", "forward_dynamics", call_aba},
    {"crba", "mass_matrix", call_crba},
    {"crba_symmetric", "mass_matrix", call_crba_symmetric},
    {"coriolis_matrix", "coriolis_matrix", call_coriolis_matrix},
    {"gravity", "gravity", call_gravity},
};

// BENCH_ONLY=<algo> restricts the run to one algorithm; BENCH_CALLS=<n> makes exactly n calls
// and prints nothing (for callgrind: instructions per call, independent of the machine's load).
int run_timings() {
  const Model model = build_arm();
  Data data(model);
  const std::vector<State> states = random_states(256, 20261213u);
  const char* only = std::getenv("BENCH_ONLY");
  const char* calls_env = std::getenv("BENCH_CALLS");
  for (const Algo& a : kAlgos) {
    if (only && std::string(only) != a.name) continue;
    if (calls_env) {
      const long calls = std::atol(calls_env);
      for (long k = 0; k < calls; ++k) a.fn(model, data, states[static_cast<size_t>(k) % states.size()]);
      continue;
    }
    print_timing(a.name, a.compare_with,
                 time_per_call(states, [&](const State& s) { a.fn(model, data, s); }));
  }
  return 0;
}

// ---- reference values ----------------------------------------------------------------------

void print_vec(const char* key, const VecX& v, bool comma = true) {
  std::printf("      \"%s\": [", key);
  for (int i = 0; i < v.size(); ++i) std::printf("%s%.17g", i ? ", " : "", v[i]);
  std::printf("]%s\n", comma ? "," : "");
}

void print_mat(const char* key, const MatX& m, bool comma = true) {
  std::printf("      \"%s\": [\n", key);
  for (int r = 0; r < m.rows(); ++r) {
    std::printf("        [");
    for (int c = 0; c < m.cols(); ++c) std::printf("%s%.17g", c ? ", " : "", m(r, c));
    std::printf("]%s\n", r + 1 < m.rows() ? "," : "");
  }
  std::printf("      ]%s\n", comma ? "," : "");
}

VecX vec7(std::initializer_list<double> x) {
  VecX v(kN);
  int i = 0;
  for (double e : x) v[i++] = e;
  return v;
}

int run_reference() {
  const Model model = build_arm();
  Data data(model);

  struct Case {
    const char* name;
    VecX q, dq, ddq;
  };
  const std::vector<Case> cases = {
      // SPEC.md waypoint 1 (Table 5 column 1), at rest: RNEA = G.
      {"waypoint1_rest", vec7({0.0, -1.2217, 1.0472, 0.5236, 0.6109, 1.7453, 0.0}), VecX::Zero(kN),
       VecX::Zero(kN)},
      // Waypoint 1 with velocities and accelerations of the size the trajectory reaches.
      {"waypoint1_moving", vec7({0.0, -1.2217, 1.0472, 0.5236, 0.6109, 1.7453, 0.0}),
       vec7({0.3, -0.5, 0.7, -0.9, 1.1, -1.3, 1.5}), vec7({1.0, -0.8, 0.6, -0.4, 0.2, 2.0, -3.0})},
      // Waypoint 5 (Table 5/6 column 5), moving.
      {"waypoint5_moving", vec7({0.6981, -1.3089, 0.9599, 0.1745, 0.8727, 1.6581, 0.2618}),
       vec7({-1.2, 0.8, -0.4, 1.6, -2.0, 0.9, -0.3}), vec7({-2.5, 1.5, 3.0, -1.0, 0.5, -2.2, 1.1})},
      // An arbitrary state with every joint away from the tables, fast.
      {"arbitrary_fast", vec7({-2.1, -0.95, 0.75, 1.05, -0.2, 2.3, 2.7}),
       vec7({2.5, -2.4, 3.0, -3.1, 3.3, -3.2, 3.0}), vec7({3.5, -3.5, 3.4, -3.3, 3.2, -3.1, 3.0})},
  };

  std::printf("{\n");
  std::printf("  \"generator\": \"tools/bench/pinocchio_bench.cpp --reference\",\n");
  std::printf("  \"pinocchio_version\": \"%s\",\n", PINOCCHIO_VERSION);
  std::printf(
      "  \"conventions\": \"modified D-H; joint placement RotX(alpha_prev) TransX(a_prev) TransZ(d), "
      "revolute Z; inertia about CoM, axes of frame i; D full symmetric (row-major); "
      "coriolis is Pinocchio's computeCoriolisMatrix (Christoffel-consistent, dD/dt - 2C skew); "
      "rnea = D ddq + C dq + G\",\n");
  std::printf("  \"gravity\": %.17g,\n", kGravity);
  std::printf("  \"dh\": [\n");
  for (int i = 0; i < kN; ++i)
    std::printf("    {\"alpha_prev\": %.17g, \"a_prev\": %.17g, \"d\": %.17g}%s\n",
                kDh[i].alpha_prev_deg * kPi / 180.0, kDh[i].a_prev_m, kDh[i].d_m, i + 1 < kN ? "," : "");
  std::printf("  ],\n  \"links\": [\n");
  for (int i = 0; i < kN; ++i) {
    const Link& l = kLinks[i];
    std::printf(
        "    {\"mass\": %.17g, \"com\": [%.17g, %.17g, %.17g], \"inertia_com\": [[%.17g, %.17g, %.17g], "
        "[%.17g, %.17g, %.17g], [%.17g, %.17g, %.17g]]}%s\n",
        l.mass, l.com[0], l.com[1], l.com[2], l.xx, l.xy, l.xz, l.xy, l.yy, l.yz, l.xz, l.yz, l.zz,
        i + 1 < kN ? "," : "");
  }
  std::printf("  ],\n  \"cases\": [\n");
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    MatX d = pinocchio::crba(model, data, c.q);
    d.triangularView<Eigen::StrictlyLower>() = d.transpose().triangularView<Eigen::StrictlyLower>();
    const VecX tau = pinocchio::rnea(model, data, c.q, c.dq, c.ddq);
    const VecX g = pinocchio::computeGeneralizedGravity(model, data, c.q);
    const MatX cor = pinocchio::computeCoriolisMatrix(model, data, c.q, c.dq);
    const VecX ddq_aba = pinocchio::aba(model, data, c.q, c.dq, tau);  // round trip of rnea
    std::printf("    {\n      \"name\": \"%s\",\n", c.name);
    print_vec("q", c.q);
    print_vec("dq", c.dq);
    print_vec("ddq", c.ddq);
    print_mat("mass_matrix", d);
    print_vec("inverse_dynamics", tau);
    print_vec("gravity", g);
    print_mat("coriolis_matrix", cor);
    print_vec("aba_of_inverse_dynamics", ddq_aba, false);
    std::printf("    }%s\n", k + 1 < cases.size() ? "," : "");
  }
  std::printf("  ]\n}\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--reference") return run_reference();
  if (argc > 1) {
    std::fprintf(stderr, "usage: %s [--reference]\n", argv[0]);
    return 2;
  }
  return run_timings();
}
