// The cost of calling the controller through the C ABI from C++, over the same calls made from
// Rust (`aiauv_controller_time_updates`: the loop of `Controller::update` inside the library).
// Rounds alternate the two so that both see the same machine load, and both halves of a round
// start from copies of one controller (the same work); the figure is the median of the per-round
// differences. Run with `bash scripts/bench-capi.sh` (release build).
//
// Usage: call_overhead [built-in] [rate_hz] [calls_per_round] [rounds]  (defaults: paper-case2,
// 1000, 20, 5001: short rounds, so that few are cut by the scheduler on a busy machine)
#include "aiauv.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 == 1 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}
}  // namespace

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "paper-case2";
  const double rate = argc > 2 ? std::atof(argv[2]) : 1000.0;
  const std::size_t calls = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 20;
  const std::size_t rounds = argc > 4 ? std::strtoul(argv[4], nullptr, 10) : 5001;
  try {
    aiauv::Options o;
    o.controller_rate = rate;
    auto ctrl = aiauv::Controller::from_builtin(name, o);
    std::vector<double> xi0(ctrl.xi0().begin(), ctrl.xi0().end());
    o.xi0 = xi0;
    auto sim = aiauv::Sim::from_builtin(name, o);
    // One second of the closed loop, so the measurement is past the stiff start.
    const double dt = ctrl.dt();
    std::size_t k = 0;
    for (; k < static_cast<std::size_t>(rate); ++k) {
      ctrl.update(static_cast<double>(k) * dt, sim.measure());
      sim.hold(ctrl);
      sim.advance(static_cast<double>(k + 1) * dt);
    }
    AiauvMeasurement m = sim.measure();
    std::vector<double> q(m.q, m.q + m.q_len), qdot(m.qdot, m.qdot + m.qdot_len);
    std::vector<AiauvObstacleState> obs(m.obstacles, m.obstacles + m.obstacles_len);
    AiauvMeasurement mm = m;
    mm.q = q.data();
    mm.qdot = qdot.data();
    mm.obstacles = obs.data();
    std::vector<double> cpp, rust, diff;
    // Both halves of a round start from copies of the same controller at the same times: the
    // same work (ξ, its adaptive step, the filter's state).
    const double t = static_cast<double>(k) * dt;
    for (std::size_t r = 0; r < rounds; ++r) {
      auto a = ctrl.clone(), b = ctrl.clone();
      auto start = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < calls; ++i) {
        if (a.try_update(t + static_cast<double>(i) * dt, mm) != AIAUV_STATUS_OK) {
          std::fprintf(stderr, "update: %s\n", a.message());
          return 1;
        }
      }
      const double c = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
                       static_cast<double>(calls);
      double s = 0.0;
      if (aiauv_controller_time_updates(b.handle(), t, &mm, calls, &s) != AIAUV_STATUS_OK) {
        std::fprintf(stderr, "time_updates: %s\n", b.message());
        return 1;
      }
      cpp.push_back(c);
      rust.push_back(s);
      diff.push_back(c - s);
    }
    std::printf(
        "%s at %.0f Hz (n = %zu, %zu obstacles), %zu rounds x %zu calls: C++ through the ABI "
        "%.3f us, Rust %.3f us per call (medians); overhead %+.3f us (median of the rounds' "
        "differences; quartiles %+.3f .. %+.3f)\n",
        name.c_str(), rate, ctrl.n(), ctrl.obstacle_count(), rounds, calls, 1e6 * median(cpp),
        1e6 * median(rust), 1e6 * median(diff), 1e6 * [&] {
          auto d = diff;
          std::sort(d.begin(), d.end());
          return d[d.size() / 4];
        }(), 1e6 * [&] {
          auto d = diff;
          std::sort(d.begin(), d.end());
          return d[(3 * d.size()) / 4];
        }());
  } catch (const aiauv::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
