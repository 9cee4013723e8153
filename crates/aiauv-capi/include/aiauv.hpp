// aiauv.hpp: a header-only C++20 wrapper over the C ABI of aiauv.h.
//
// RAII handles (move-only), std::span views of the library's arrays, and two ways to see an
// error: the throwing calls (`update`, creation, ...) raise aiauv::Error carrying the status and
// the library's message; the `try_` calls are noexcept and return the status (the message is then
// `message()`), for a real-time loop that must not unwind. Nothing here allocates in `update`.
#ifndef AIAUV_HPP
#define AIAUV_HPP

#include "aiauv.h"

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace aiauv {

/// A failed call: its status and the library's message.
class Error : public std::runtime_error {
public:
  Error(AiauvStatus status, const char* message)
      : std::runtime_error(std::string(aiauv_status_name(status)) + ": " + message),
        status_(status) {}
  AiauvStatus status() const noexcept { return status_; }

private:
  AiauvStatus status_;
};

namespace detail {
// The message is read after the call (a function argument's order of evaluation is unspecified).
template <class Call, class Message>
inline void check(Call call, Message message) {
  const AiauvStatus s = call();
  if (s != AIAUV_STATUS_OK) throw Error(s, message());
}
inline std::span<const double> view(const double* p, std::size_t n) noexcept {
  return p == nullptr ? std::span<const double>() : std::span<const double>(p, n);
}
}  // namespace detail

/// Settings that override the scenario's (see AiauvOptions).
struct Options {
  /// ξ(0), 2n entries; empty: the scenario's, or the ξ(0) search.
  std::span<const double> xi0 = {};
  /// Call rate (Hz); 0: the scenario's.
  double controller_rate = 0.0;

  AiauvOptions c() const noexcept { return AiauvOptions{xi0.data(), xi0.size(), controller_rate}; }
};

/// A measurement over the caller's arrays (borrowed: they must outlive the update).
inline AiauvMeasurement measurement(std::span<const double> q, std::span<const double> qdot,
                                    const std::array<double, 3>& base_position = {0, 0, 0},
                                    const std::array<double, 4>& base_orientation = {1, 0, 0, 0},
                                    const std::array<double, 6>& base_twist = {0, 0, 0, 0, 0, 0},
                                    std::span<const AiauvObstacleState> obstacles = {}) noexcept {
  AiauvMeasurement m{};
  m.q = q.data();
  m.q_len = q.size();
  m.qdot = qdot.data();
  m.qdot_len = qdot.size();
  for (int i = 0; i < 3; ++i) m.base_position[i] = base_position[i];
  for (int i = 0; i < 4; ++i) m.base_orientation[i] = base_orientation[i];
  for (int i = 0; i < 6; ++i) m.base_twist[i] = base_twist[i];
  m.obstacles = obstacles.data();
  m.obstacles_len = obstacles.size();
  return m;
}

/// Views of the barrier margins of the last update.
struct Margins {
  std::span<const double> pair_clearance, pair_pole, obstacle_clearance;
};

/// The controller component (aiauv_control::Controller) of a scenario.
class Controller {
public:
  static Controller from_file(const std::string& path, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvController** out) {
      return aiauv_controller_from_file(path.c_str(), c, out);
    }, o);
  }
  static Controller from_toml(std::string_view toml, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvController** out) {
      return aiauv_controller_from_toml(toml.data(), toml.size(), c, out);
    }, o);
  }
  static Controller from_builtin(const std::string& name, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvController** out) {
      return aiauv_controller_from_builtin(name.c_str(), c, out);
    }, o);
  }

  Controller(Controller&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Controller& operator=(Controller&& o) noexcept {
    if (this != &o) {
      aiauv_controller_free(h_);
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  ~Controller() { aiauv_controller_free(h_); }

  /// An independent copy (its own ξ and telemetry); allocates.
  Controller clone() const {
    AiauvController* h = nullptr;
    detail::check([&] { return aiauv_controller_clone(h_, &h); },
                  [&] { return aiauv_last_error_message(); });
    return Controller(h);
  }

  /// One period at `t` (s); throws aiauv::Error on a refused measurement (ξ unchanged then).
  void update(double t, const AiauvMeasurement& m) {
    detail::check([&] { return aiauv_controller_update(h_, t, &m); }, [&] { return message(); });
  }
  /// As update, without exceptions: the status (the message is message()).
  AiauvStatus try_update(double t, const AiauvMeasurement& m) noexcept {
    return aiauv_controller_update(h_, t, &m);
  }
  /// The message of the last call on this handle (empty after a success).
  const char* message() const noexcept { return aiauv_controller_message(h_); }

  std::span<const double> command() const noexcept { return get(aiauv_controller_command); }
  std::span<const double> thrust() const noexcept { return get(aiauv_controller_thrust); }
  std::span<const double> u_star() const noexcept { return get(aiauv_controller_u_star); }
  std::span<const double> w_star() const noexcept { return get(aiauv_controller_w_star); }
  std::span<const double> u_applied() const noexcept { return get(aiauv_controller_u_applied); }
  std::span<const double> xi() const noexcept { return get(aiauv_controller_xi); }
  std::span<const double> xi0() const noexcept { return get(aiauv_controller_xi0); }
  std::span<const double> xi_dot() const noexcept { return get(aiauv_controller_xi_dot); }
  std::span<const double> error_state() const noexcept {
    return get(aiauv_controller_error_state);
  }
  std::span<const double> q_desired() const noexcept { return get(aiauv_controller_q_desired); }
  std::span<const double> q_initial() const noexcept { return get(aiauv_controller_q_initial); }

  AiauvCertificate certificate() {
    AiauvCertificate c{};
    detail::check([&] { return aiauv_controller_certificate(h_, &c); }, [&] { return message(); });
    return c;
  }
  Margins margins() {
    AiauvMargins m{};
    detail::check([&] { return aiauv_controller_margins(h_, &m); }, [&] { return message(); });
    return {detail::view(m.pair_clearance, m.pairs), detail::view(m.pair_pole, m.pairs),
            detail::view(m.obstacle_clearance, m.obstacle_clearance_len)};
  }
  AiauvFilterReport filter_report() {
    AiauvFilterReport r{};
    detail::check([&] { return aiauv_controller_filter_report(h_, &r); }, [&] { return message(); });
    return r;
  }
  void set_xi(std::span<const double> xi) {
    detail::check([&] { return aiauv_controller_set_xi(h_, xi.data(), xi.size()); }, [&] { return message(); });
  }

  std::size_t n() const noexcept { return aiauv_controller_n(h_); }
  double dt() const noexcept { return aiauv_controller_dt(h_); }
  double time() const noexcept { return aiauv_controller_time(h_); }
  std::size_t obstacle_count() const noexcept { return aiauv_controller_obstacle_count(h_); }
  std::size_t thruster_count() const noexcept { return aiauv_controller_thruster_count(h_); }
  bool drives_torques() const noexcept { return aiauv_controller_drives_torques(h_); }
  std::string_view obstacle_name(std::size_t k) const noexcept {
    const char* s = aiauv_controller_obstacle_name(h_, k);
    return s == nullptr ? std::string_view() : std::string_view(s);
  }

  AiauvController* handle() noexcept { return h_; }
  const AiauvController* handle() const noexcept { return h_; }

private:
  explicit Controller(AiauvController* h) noexcept : h_(h) {}
  template <class F>
  static Controller make(F f, const Options& o) {
    AiauvOptions c = o.c();
    AiauvController* h = nullptr;
    detail::check([&] { return f(&c, &h); }, [&] { return aiauv_last_error_message(); });
    return Controller(h);
  }
  std::span<const double> get(const double* (*f)(const AiauvController*, size_t*)) const noexcept {
    std::size_t n = 0;
    const double* p = f(h_, &n);
    return detail::view(p, n);
  }
  AiauvController* h_;
};

/// The Rust sampled-data loop's samples (aiauv_sim_run_sampled).
class Trajectory {
public:
  Trajectory(Trajectory&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Trajectory& operator=(Trajectory&& o) noexcept {
    if (this != &o) {
      aiauv_trajectory_free(h_);
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  Trajectory(const Trajectory&) = delete;
  Trajectory& operator=(const Trajectory&) = delete;
  ~Trajectory() { aiauv_trajectory_free(h_); }

  std::size_t rows() const noexcept { return shape().first; }
  std::size_t columns() const noexcept { return shape().second; }
  /// The index of a column (`"t"`, `"q1"`, `"tau1"`, `"base_x"`, ...), if there is one.
  std::optional<std::size_t> column(const std::string& name) const noexcept {
    std::ptrdiff_t k = aiauv_trajectory_column(h_, name.c_str());
    return k < 0 ? std::nullopt : std::optional<std::size_t>(static_cast<std::size_t>(k));
  }
  double at(std::size_t row, std::size_t col) const noexcept {
    std::size_t r = 0, c = 0;
    const double* p = aiauv_trajectory_data(h_, &r, &c);
    return p[row * c + col];
  }
  /// Why the run stopped early, or nullptr when it completed.
  const char* failure() const noexcept { return aiauv_trajectory_failure(h_); }

private:
  friend class Sim;
  explicit Trajectory(AiauvTrajectory* h) noexcept : h_(h) {}
  std::pair<std::size_t, std::size_t> shape() const noexcept {
    std::size_t r = 0, c = 0;
    aiauv_trajectory_data(h_, &r, &c);
    return {r, c};
  }
  AiauvTrajectory* h_;
};

/// The simulated plant of a scenario, for software-in-the-loop tests (not for the vehicle).
class Sim {
public:
  static Sim from_file(const std::string& path, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvSim** out) {
      return aiauv_sim_from_file(path.c_str(), c, out);
    }, o);
  }
  static Sim from_toml(std::string_view toml, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvSim** out) {
      return aiauv_sim_from_toml(toml.data(), toml.size(), c, out);
    }, o);
  }
  static Sim from_builtin(const std::string& name, const Options& o = {}) {
    return make([&](const AiauvOptions* c, AiauvSim** out) {
      return aiauv_sim_from_builtin(name.c_str(), c, out);
    }, o);
  }
  Sim(Sim&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Sim& operator=(Sim&& o) noexcept {
    if (this != &o) {
      aiauv_sim_free(h_);
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  Sim(const Sim&) = delete;
  Sim& operator=(const Sim&) = delete;
  ~Sim() { aiauv_sim_free(h_); }

  /// What the vehicle measures now (views into the plant, valid until its next call).
  AiauvMeasurement measure() {
    AiauvMeasurement m{};
    detail::check([&] { return aiauv_sim_measure(h_, &m); }, [&] { return message(); });
    return m;
  }
  /// Holds the controller's last output (command, thrust, u_applied, w*) until the next call.
  void hold(const Controller& c) {
    auto cmd = c.command(), f = c.thrust(), u = c.u_applied(), w = c.w_star();
    AiauvHold h{cmd.data(), cmd.size(), f.data(), f.size(), u.data(), u.size(), w.data(), w.size()};
    detail::check([&] { return aiauv_sim_hold(h_, &h); }, [&] { return message(); });
  }
  /// Integrates the plant under the held command to `t_to` (s).
  void advance(double t_to) { detail::check([&] { return aiauv_sim_advance(h_, t_to); }, [&] { return message(); }); }
  /// The Rust sampled-data loop of the same scenario from the same ξ(0).
  Trajectory run_sampled() const {
    AiauvTrajectory* t = nullptr;
    detail::check([&] { return aiauv_sim_run_sampled(h_, &t); }, [&] { return aiauv_last_error_message(); });
    return Trajectory(t);
  }

  std::span<const double> state() const noexcept {
    std::size_t n = 0;
    const double* p = aiauv_sim_state(h_, &n);
    return detail::view(p, n);
  }
  std::span<const double> quadratures() const noexcept {
    std::size_t n = 0;
    const double* p = aiauv_sim_quadratures(h_, &n);
    return detail::view(p, n);
  }
  std::span<const double> applied_torques() const noexcept {
    std::size_t n = 0;
    const double* p = aiauv_sim_applied_torques(h_, &n);
    return detail::view(p, n);
  }
  double time() const noexcept { return aiauv_sim_time(h_); }
  double t_end() const noexcept { return aiauv_sim_t_end(h_); }
  double controller_rate() const noexcept { return aiauv_sim_controller_rate(h_); }
  const char* message() const noexcept { return aiauv_sim_message(h_); }
  AiauvSim* handle() noexcept { return h_; }

private:
  explicit Sim(AiauvSim* h) noexcept : h_(h) {}
  template <class F>
  static Sim make(F f, const Options& o) {
    AiauvOptions c = o.c();
    AiauvSim* h = nullptr;
    detail::check([&] { return f(&c, &h); }, [&] { return aiauv_last_error_message(); });
    return Sim(h);
  }
  AiauvSim* h_;
};

}  // namespace aiauv

#endif  // AIAUV_HPP
