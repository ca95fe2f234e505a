// Pinocchio's RNEA, CRBA and ABA on the Franka Emika Panda, timed on the ring of states the Rust
// benches use (benches/chain.rs, group `plant`, ids chain_{rnea,crba,fd}_n7), so that
// `cargo xtask bench --peers` can set our chain against Pinocchio (see README.md beside this file).
//
// Usage: timer MODEL.txt OUT.json
//   MODEL.txt: the model's text serialization, written by export_model.py from the shipped URDF;
//   OUT.json:  ns per call (the median of 7 passes, and the best pass) of each algorithm.
//
// The ring is benches/chain.rs's: the same 64-bit LCG, the same seeds and the same order of
// draws. `ring::<7>(7, 20.0)` draws, for each of the 1 024 entries, q (7 values in ±π), then q̇
// (7 in ±2 rad/s), then τ (7 in ±20 N·m); the RNEA ring then draws q̈ (7 in ±5 rad/s² per
// entry, seed 77) over the same entries. Each call reads its inputs from memory and its result is
// kept (an empty asm statement with a memory clobber), as criterion's black_box does.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#ifndef TIMER_FLAGS
#define TIMER_FLAGS "unknown"
#endif

namespace {

constexpr std::size_t RING = 1024;
constexpr int N = 7;
constexpr int PASSES = 7;
// Calls per pass: 32 walks of the ring (about 10 ms per pass at 300 ns per call).
constexpr std::size_t CALLS = 32 * RING;

// benches/chain.rs's `lcg`: a 64-bit LCG, its top 53 bits as a value in [-1, 1).
double lcg(std::uint64_t &state) {
  state = state * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(state >> 11) / static_cast<double>(1ULL << 52) - 1.0;
}

using Vec = Eigen::Matrix<double, N, 1>;

struct Entry {
  Vec q, v, tau, a;
};

std::vector<Entry> ring() {
  std::vector<Entry> r(RING);
  std::uint64_t s = 7;
  for (auto &e : r) {
    for (int i = 0; i < N; ++i) e.q[i] = 3.14159265358979323846 * lcg(s);
    for (int i = 0; i < N; ++i) e.v[i] = 2.0 * lcg(s);
    for (int i = 0; i < N; ++i) e.tau[i] = 20.0 * lcg(s);
  }
  std::uint64_t s_acc = 77;
  for (auto &e : r) {
    for (int i = 0; i < N; ++i) e.a[i] = 5.0 * lcg(s_acc);
  }
  return r;
}

template <typename T> void keep(T const &value) { asm volatile("" : : "g"(&value) : "memory"); }

struct Timing {
  double median;
  double best;
};

// Runs `call(entry)` CALLS times over the ring, PASSES times; ns per call.
template <typename F> Timing time_it(std::vector<Entry> const &r, F call) {
  std::array<double, PASSES> ns{};
  for (std::size_t i = 0; i < RING; ++i) call(r[i]); // warm-up
  for (auto &pass : ns) {
    auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < CALLS; ++i) call(r[i & (RING - 1)]);
    auto stop = std::chrono::steady_clock::now();
    pass = std::chrono::duration<double, std::nano>(stop - start).count() / CALLS;
  }
  std::sort(ns.begin(), ns.end());
  return {ns[PASSES / 2], ns[0]};
}

} // namespace

int main(int argc, char **argv) {
  if (argc != 3) {
    std::cerr << "usage: timer MODEL.txt OUT.json\n";
    return 2;
  }
  pinocchio::Model model;
  try {
    model.loadFromText(argv[1]);
  } catch (std::exception const &e) {
    std::cerr << "timer: cannot load the model from " << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  if (model.nq != N || model.nv != N) {
    std::cerr << "timer: the model has nq = " << model.nq << ", nv = " << model.nv
              << "; expected " << N << "\n";
    return 1;
  }
  pinocchio::Data data(model);
  auto const r = ring();

  auto rnea = time_it(r, [&](Entry const &e) {
    keep(pinocchio::rnea(model, data, e.q, e.v, e.a));
  });
  auto crba = time_it(r, [&](Entry const &e) { keep(pinocchio::crba(model, data, e.q)); });
  auto fd = time_it(r, [&](Entry const &e) {
    keep(pinocchio::aba(model, data, e.q, e.v, e.tau));
  });

  // The ring's first state's results, which benches/chain.rs checks against our chain (when
  // `cargo xtask bench --peers` hands it this file): τ by RNEA at (q, q̇, q̈), the whole M(q) by
  // CRBA (Pinocchio fills its upper triangle; the lower is mirrored here) and q̈ by ABA at
  // (q, q̇, τ), under the model's own gravity, which is written beside them.
  Entry const &e0 = r[0];
  Vec tau0 = pinocchio::rnea(model, data, e0.q, e0.v, e0.a);
  pinocchio::crba(model, data, e0.q);
  Eigen::Matrix<double, N, N> m0 = data.M;
  m0.triangularView<Eigen::StrictlyLower>() = m0.transpose().triangularView<Eigen::StrictlyLower>();
  Vec ddq0 = pinocchio::aba(model, data, e0.q, e0.v, e0.tau);
  auto list = [](double const *x, int n) {
    std::string s = "[";
    char b[32];
    for (int i = 0; i < n; ++i) {
      std::snprintf(b, sizeof b, "%s%.17g", i == 0 ? "" : ", ", x[i]);
      s += b;
    }
    return s + "]";
  };
  // Row-major, as the Rust side reads it.
  std::array<double, N * N> m_rows{};
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) m_rows[i * N + j] = m0(i, j);
  Eigen::Vector3d gravity = model.gravity.linear();
  std::string checks = "\"check_state\": 0, \"check_gravity\": " + list(gravity.data(), 3) +
                       ", \"check_rnea_tau\": " + list(tau0.data(), N) +
                       ", \"check_crba_m\": " + list(m_rows.data(), N * N) +
                       ", \"check_fd_ddq\": " + list(ddq0.data(), N);

  std::ofstream out(argv[2]);
  char buf[8192];
  std::snprintf(buf, sizeof buf,
                "{\"version\": \"%s\", \"compiler\": \"%s\", \"flags\": \"%s\", "
                "\"passes\": %d, \"calls_per_pass\": %zu, "
                "\"pinocchio_rnea_n7\": %.3f, \"pinocchio_crba_n7\": %.3f, "
                "\"pinocchio_fd_n7\": %.3f, "
                "\"pinocchio_rnea_n7_best\": %.3f, \"pinocchio_crba_n7_best\": %.3f, "
                "\"pinocchio_fd_n7_best\": %.3f, %s}\n",
                PINOCCHIO_VERSION, __VERSION__, TIMER_FLAGS, PASSES, CALLS, rnea.median,
                crba.median, fd.median, rnea.best, crba.best, fd.best, checks.c_str());
  out << buf;
  if (!out) {
    std::cerr << "timer: cannot write " << argv[2] << "\n";
    return 1;
  }
  std::cout << buf;
  return 0;
}
