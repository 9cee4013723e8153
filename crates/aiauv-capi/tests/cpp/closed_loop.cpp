// The C ABI from C++: the paper's case 2 closed loop run from C++ (the controller and the Rust
// plant through the same ABI) against the Rust sampled-data loop of the same scenario, and the
// errors a bad measurement or a bad scenario gives. Exits non-zero on any failed check.
//
// Usage: closed_loop [rate_hz]   (default 500)
#include "aiauv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

int failures = 0;

void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAIL: %s\n", what.c_str());
    ++failures;
  }
}

bool contains(const char* s, const char* part) { return std::strstr(s, part) != nullptr; }

/// One row of the C++ loop: the plant state at the end of a period and what was held in it.
struct Row {
  double t;
  std::vector<double> y, command, u_star;
};

/// |a - b| / max(1, |b|): the measure of the ≤ 1e-12 criterion.
double rel(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

void closed_loop(double rate) {
  aiauv::Options o;
  o.controller_rate = rate;
  // The controller searches ξ(0) as `aiauv run` does; the plant and the Rust loop start from it.
  auto ctrl = aiauv::Controller::from_builtin("paper-case2", o);
  std::vector<double> xi0(ctrl.xi0().begin(), ctrl.xi0().end());
  o.xi0 = xi0;
  auto sim = aiauv::Sim::from_builtin("paper-case2", o);
  expect(ctrl.drives_torques() && ctrl.n() == 8 && xi0.size() == 16, "case 2: 8 joints, torques");
  expect(std::abs(ctrl.dt() - 1.0 / rate) == 0.0, "the controller's period is 1 / rate");

  // The loop of `aiauv run` with `simulation.controller_rate`: call at t_k = k / rate, hold,
  // integrate the plant to t_{k+1} (the last period clipped at t_end).
  const double period = 1.0 / rate, t_end = sim.t_end();
  const std::size_t n = ctrl.n();
  std::vector<Row> rows;
  rows.push_back({0.0, {sim.state().begin(), sim.state().end()}, {}, {}});
  std::size_t calls = 0;
  for (std::size_t k = 0;; ++k) {
    const double t0 = static_cast<double>(k) * period;
    if (t0 >= t_end - 1e-12 * std::max(t_end, 1.0)) break;
    const double t1 = std::min(static_cast<double>(k + 1) * period, t_end);
    AiauvMeasurement m = sim.measure();
    ctrl.update(t0, m);
    ++calls;
    sim.hold(ctrl);
    sim.advance(t1);
    rows.push_back({t1,
                    {sim.state().begin(), sim.state().end()},
                    {ctrl.command().begin(), ctrl.command().end()},
                    {ctrl.u_star().begin(), ctrl.u_star().end()}});
  }
  // The certificate and the filter's activity read through the ABI at the last call.
  AiauvCertificate cert = ctrl.certificate();
  std::printf("certificate at the last call: hji1 = %.3e, hji2 = %.3e, v1 = %.3e, v2 = %.3e\n",
              cert.hji1, cert.hji2, cert.v1, cert.v2);
  expect(cert.hji1 >= 0.0 && cert.hji2 <= 0.0, "the HJI certificate holds at the last call");
  expect(!ctrl.filter_report().present, "case 2 has no safety filter");
  expect(ctrl.thrust().size() == 7, "case 2's vehicle has 7 thrusters");

  // The Rust loop.
  aiauv::Trajectory ref = sim.run_sampled();
  expect(ref.failure() == nullptr, "the Rust sampled-data run completes");
  auto col = [&](const std::string& name) {
    auto c = ref.column(name);
    if (!c) {
      std::fprintf(stderr, "FAIL: no column %s\n", name.c_str());
      std::exit(1);
    }
    return *c;
  };
  const std::size_t tc = col("t");
  double worst = 0.0;
  std::string worst_at;
  auto cmp = [&](double a, double b, const std::string& what) {
    double d = rel(a, b);
    if (!(d <= worst)) {
      worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
      worst_at = what;
    }
  };
  std::size_t matched = 0, r = 0;
  for (std::size_t j = 0; j < ref.rows(); ++j) {
    const double t = ref.at(j, tc);
    while (r < rows.size() && rows[r].t < t - 1e-9) ++r;
    if (r == rows.size() || std::abs(rows[r].t - t) > 1e-9) continue;
    const Row& row = rows[r];
    ++matched;
    const std::string at = " at t = " + std::to_string(t);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string s = std::to_string(i + 1);
      cmp(row.y[7 + i], ref.at(j, col("q" + s)), "q" + s + at);
      cmp(row.y[13 + n + i], ref.at(j, col("qdot" + s)), "qdot" + s + at);
      if (j > 0) {
        // The row at the end of a period shows what was held in it.
        cmp(row.command[i], ref.at(j, col("tau" + s)), "tau" + s + at);
        cmp(row.u_star[i], ref.at(j, col("u" + s)), "u" + s + at);
      }
    }
    const char* base[3] = {"base_x", "base_y", "base_z"};
    for (int i = 0; i < 3; ++i) cmp(row.y[i], ref.at(j, col(base[i])), base[i] + at);
    double qn = 0.0;
    for (int i = 3; i < 7; ++i) qn += row.y[i] * row.y[i];
    const char* quat[4] = {"quat_w", "quat_x", "quat_y", "quat_z"};
    for (int i = 0; i < 4; ++i)
      cmp(row.y[3 + i] / std::sqrt(qn), ref.at(j, col(quat[i])), quat[i] + at);
  }
  std::printf(
      "case 2 at %.0f Hz, %.1f s: %zu calls from C++; %zu of %zu Rust samples compared; largest "
      "deviation %.3e (relative to max(1, |value|)) in %s\n",
      rate, t_end, calls, matched, ref.rows(), worst, worst_at.c_str());
  expect(matched == ref.rows() && matched > 100, "every Rust sample has its C++ counterpart");
  expect(worst <= 1e-12, "the C++ loop reproduces the Rust sampled-data run to 1e-12");
}

void bad_measurements() {
  aiauv::Options o;
  o.controller_rate = 500.0;
  std::vector<double> xi0(16, 0.0);
  o.xi0 = xi0;
  auto ctrl = aiauv::Controller::from_builtin("paper-case2", o);
  auto sim = aiauv::Sim::from_builtin("paper-case2", o);
  AiauvMeasurement m = sim.measure();
  std::vector<double> q(m.q, m.q + m.q_len), qdot(m.qdot, m.qdot + m.qdot_len);
  ctrl.update(0.0, aiauv::measurement(q, qdot));
  std::vector<double> xi(ctrl.xi().begin(), ctrl.xi().end());

  // NaN: the status, and the message naming the field, the entry and the value.
  q[3] = std::nan("");
  AiauvStatus s = ctrl.try_update(0.002, aiauv::measurement(q, qdot));
  expect(s == AIAUV_STATUS_NON_FINITE, "a NaN joint angle is NON_FINITE");
  expect(std::strcmp(ctrl.message(), "the measured q[3] = NaN is not a finite number") == 0,
         std::string("the NaN message: ") + ctrl.message());
  expect(std::equal(xi.begin(), xi.end(), ctrl.xi().begin()), "ξ is unchanged by a refused call");
  q[3] = 0.0;

  // Wrong length.
  s = ctrl.try_update(0.002, aiauv::measurement(std::span<const double>(q).first(7), qdot));
  expect(s == AIAUV_STATUS_WRONG_LENGTH, "7 joint angles is WRONG_LENGTH");
  expect(std::strcmp(ctrl.message(), "q has 7 entries where 8 are needed") == 0,
         std::string("the length message: ") + ctrl.message());

  // The exception of the throwing call carries the status and the message.
  qdot[0] = std::numeric_limits<double>::infinity();
  try {
    ctrl.update(0.002, aiauv::measurement(q, qdot));
    expect(false, "an infinite rate throws");
  } catch (const aiauv::Error& e) {
    expect(e.status() == AIAUV_STATUS_NON_FINITE, "the exception's status");
    expect(contains(e.what(), "non_finite: the measured qdot[0] = inf"),
           std::string("the exception's text: ") + e.what());
  }
  qdot[0] = 0.0;

  // A zero quaternion; a NaN time; a NULL measurement.
  s = ctrl.try_update(0.002, aiauv::measurement(q, qdot, {0, 0, 0}, {0, 0, 0, 0}));
  expect(s == AIAUV_STATUS_BAD_MEASUREMENT && contains(ctrl.message(), "unit quaternion"),
         std::string("a zero quaternion: ") + ctrl.message());
  s = ctrl.try_update(std::nan(""), aiauv::measurement(q, qdot));
  expect(s == AIAUV_STATUS_INVALID_ARGUMENT && contains(ctrl.message(), "t = NaN"),
         std::string("a NaN time: ") + ctrl.message());
  s = aiauv_controller_update(ctrl.handle(), 0.002, nullptr);
  expect(s == AIAUV_STATUS_NULL_ARGUMENT && contains(ctrl.message(), "measurement is NULL"),
         std::string("a NULL measurement: ") + ctrl.message());
  expect(aiauv_controller_update(nullptr, 0.0, &m) == AIAUV_STATUS_NULL_ARGUMENT,
         "a NULL handle");

  // A good call clears the message.
  s = ctrl.try_update(0.002, aiauv::measurement(q, qdot));
  expect(s == AIAUV_STATUS_OK && ctrl.message()[0] == '\0', "a good call after bad ones");

  // The obstacles: their number, their kind, their values.
  o.xi0 = {};
  std::vector<double> xi_pipe(16, 0.0);
  o.xi0 = xi_pipe;
  auto pipe = aiauv::Controller::from_builtin("obstacle-pipe", o);
  const std::size_t no = pipe.obstacle_count();
  expect(no >= 1 && !pipe.obstacle_name(0).empty() && pipe.obstacle_name(no).empty(),
         "obstacle-pipe names its obstacles");
  s = pipe.try_update(0.0, aiauv::measurement(q, qdot));
  expect(s == AIAUV_STATUS_WRONG_LENGTH &&
             std::strstr(pipe.message(), "measurement.obstacles has 0 entries where") != nullptr,
         std::string("missing obstacles: ") + pipe.message());
  std::vector<AiauvObstacleState> obs(no);
  for (auto& ob : obs) {
    ob.kind = AIAUV_SHAPE_SPHERE;
    ob.a[0] = 5.0;
    ob.radius = 0.1;
  }
  obs[0].kind = 7;
  s = pipe.try_update(0.0, aiauv::measurement(q, qdot, {0, 0, 0}, {1, 0, 0, 0}, {}, obs));
  expect(s == AIAUV_STATUS_BAD_MEASUREMENT && contains(pipe.message(), "obstacles[0] has an unknown kind"),
         std::string("an unknown shape: ") + pipe.message());
  obs[0].kind = AIAUV_SHAPE_SPHERE;
  obs[0].velocity[2] = std::nan("");
  s = pipe.try_update(0.0, aiauv::measurement(q, qdot, {0, 0, 0}, {1, 0, 0, 0}, {}, obs));
  expect(s == AIAUV_STATUS_NON_FINITE &&
             contains(pipe.message(), "obstacles[0].velocity[2] = NaN"),
         std::string("a NaN obstacle velocity: ") + pipe.message());
}

void bad_creation() {
  AiauvController* h = reinterpret_cast<AiauvController*>(1);
  const char* toml = "name = \"x\"\n[simulation]\nt_end = -1.0\n";
  AiauvStatus s = aiauv_controller_from_toml(toml, std::strlen(toml), nullptr, &h);
  expect(s == AIAUV_STATUS_SCENARIO && h == nullptr, "bad TOML is SCENARIO, no handle");
  expect(aiauv_last_error_message()[0] != '\0',
         std::string("bad TOML's message: ") + aiauv_last_error_message());
  try {
    aiauv::Options o;
    o.controller_rate = -5.0;
    aiauv::Controller::from_builtin("paper-case2", o);
    expect(false, "a negative rate throws");
  } catch (const aiauv::Error& e) {
    expect(e.status() == AIAUV_STATUS_SCENARIO && contains(e.what(), "controller_rate"),
           std::string("a negative rate: ") + e.what());
  }
  try {
    aiauv::Controller::from_file("/nonexistent/case.toml");
    expect(false, "a missing file throws");
  } catch (const aiauv::Error& e) {
    expect(e.status() == AIAUV_STATUS_IO && contains(e.what(), "/nonexistent/case.toml"),
           std::string("a missing file: ") + e.what());
  }
  try {
    aiauv::Controller::from_builtin("paper-case9");
    expect(false, "an unknown built-in throws");
  } catch (const aiauv::Error& e) {
    expect(e.status() == AIAUV_STATUS_SCENARIO && contains(e.what(), "paper-case2"),
           std::string("an unknown built-in lists the known: ") + e.what());
  }
  try {
    std::vector<double> short_xi(3, 0.0);
    aiauv::Options o;
    o.xi0 = short_xi;
    aiauv::Controller::from_builtin("paper-case2", o);
    expect(false, "a short ξ(0) throws");
  } catch (const aiauv::Error& e) {
    expect(e.status() == AIAUV_STATUS_WRONG_LENGTH &&
               contains(e.what(), "options.xi0 has 3 entries where 16 are needed"),
           std::string("a short ξ(0): ") + e.what());
  }
  expect(aiauv_abi_version() / 10000 == AIAUV_ABI_VERSION / 10000, "the ABI major version");
}

}  // namespace

int main(int argc, char** argv) {
  const double rate = argc > 1 ? std::atof(argv[1]) : 500.0;
  try {
    bad_creation();
    bad_measurements();
    closed_loop(rate);
  } catch (const aiauv::Error& e) {
    std::fprintf(stderr, "FAIL: unexpected error: %s\n", e.what());
    return 1;
  }
  if (failures > 0) {
    std::fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  std::printf("all C++ checks passed\n");
  return 0;
}
