// A controller shaped like a ros2_control ControllerInterface (on_configure, on_activate,
// on_deactivate, update(time, period)) over the aiauv C ABI, without ROS: the few ros2_control
// types it uses are stood in for below, so the class ports by replacing them with
// rclcpp_lifecycle / hardware_interface ones. The "hardware" is the Rust plant of the same
// scenario (aiauv::Sim), stepped at the controller's rate.
//
// Build (after `cargo build -p aiauv-capi --release`), one line:
//   g++ -std=c++20 -O2 -I crates/aiauv-capi/include
//       crates/aiauv-capi/examples/ros2_style_controller.cpp
//       target/release/libaiauv_capi.a -lpthread -ldl -lm -o ros2_style_controller
// Run: ./ros2_style_controller [scenario.toml | built-in name] [seconds]
#include "aiauv.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

// ---- Stand-ins for the ros2_control types this controller touches -----------------------------
namespace ros2 {
enum class CallbackReturn { SUCCESS, FAILURE, ERROR };
enum class return_type { OK, ERROR };
struct Time {
  double seconds;
};
struct Duration {
  double seconds;
};
/// A loaned state interface: a named value the hardware writes and the controller reads.
struct StateInterface {
  std::string name;
  const double* value;
  double get_value() const { return *value; }
};
/// A loaned command interface: a named value the controller writes and the hardware reads.
struct CommandInterface {
  std::string name;
  double* value;
  bool set_value(double v) {
    *value = v;
    return true;
  }
};
}  // namespace ros2

// ---- The controller --------------------------------------------------------------------------
/// Joint efforts (and thruster forces) from the mixed H2/H∞ controller with its safety filter.
/// State interfaces, in order: `joint<i>/position` (n), `joint<i>/velocity` (n), then the base
/// `base/{x,y,z}`, `base/{qw,qx,qy,qz}`, `base/{vx,vy,vz,wx,wy,wz}` (13). Command interfaces:
/// `joint<i>/effort` (n), then `thruster<k>/force` (m).
class AiauvJointController {
public:
  struct Params {
    std::string scenario = "paper-case2";  // a scenario file (.toml) or a built-in name
    double update_rate = 500.0;            // Hz, the controller manager's rate
    std::vector<double> xi0;               // empty: the scenario's ξ(0) (or its search)
  };

  /// Builds the controller: the only step that allocates (and may search ξ(0), seconds).
  ros2::CallbackReturn on_configure(const Params& p) {
    try {
      aiauv::Options o;
      o.controller_rate = p.update_rate;
      o.xi0 = p.xi0;
      ctrl_.emplace(p.scenario.ends_with(".toml") ? aiauv::Controller::from_file(p.scenario, o)
                                                   : aiauv::Controller::from_builtin(p.scenario, o));
    } catch (const aiauv::Error& e) {
      std::fprintf(stderr, "[aiauv] configure failed: %s\n", e.what());
      return ros2::CallbackReturn::ERROR;
    }
    const std::size_t n = ctrl_->n();
    q_.assign(n, 0.0);
    qdot_.assign(n, 0.0);
    // Obstacles come from perception (set_obstacles); their number is the scenario's.
    obstacles_.assign(ctrl_->obstacle_count(), AiauvObstacleState{});
    std::printf("[aiauv] configured: n = %zu, dt = %g s, %zu thrusters, %zu obstacles\n", n,
                ctrl_->dt(), ctrl_->thruster_count(), ctrl_->obstacle_count());
    return ros2::CallbackReturn::SUCCESS;
  }

  /// Claims the interfaces and restarts ξ from ξ(0) (a re-activation starts afresh).
  ros2::CallbackReturn on_activate(std::vector<ros2::StateInterface> states,
                                   std::vector<ros2::CommandInterface> commands) {
    const std::size_t n = ctrl_->n();
    if (states.size() != 2 * n + 13 || commands.size() != n + ctrl_->thruster_count()) {
      std::fprintf(stderr, "[aiauv] activate: %zu state / %zu command interfaces, need %zu / %zu\n",
                   states.size(), commands.size(), 2 * n + 13, n + ctrl_->thruster_count());
      return ros2::CallbackReturn::ERROR;
    }
    states_ = std::move(states);
    commands_ = std::move(commands);
    std::vector<double> xi0(ctrl_->xi0().begin(), ctrl_->xi0().end());
    ctrl_->set_xi(xi0);
    return ros2::CallbackReturn::SUCCESS;
  }

  ros2::CallbackReturn on_deactivate() {
    for (auto& c : commands_) c.set_value(0.0);
    return ros2::CallbackReturn::SUCCESS;
  }

  /// One control period: read the states, update, write the efforts. Real-time safe: no
  /// allocation, no exception (a refused measurement holds the last command and reports).
  ros2::return_type update(const ros2::Time& time, const ros2::Duration& /*period*/) {
    const std::size_t n = ctrl_->n();
    for (std::size_t i = 0; i < n; ++i) {
      q_[i] = states_[i].get_value();
      qdot_[i] = states_[n + i].get_value();
    }
    std::array<double, 3> p;
    std::array<double, 4> quat;
    std::array<double, 6> twist;
    for (int k = 0; k < 3; ++k) p[k] = states_[2 * n + k].get_value();
    for (int k = 0; k < 4; ++k) quat[k] = states_[2 * n + 3 + k].get_value();
    for (int k = 0; k < 6; ++k) twist[k] = states_[2 * n + 7 + k].get_value();
    AiauvMeasurement m = aiauv::measurement(q_, qdot_, p, quat, twist, obstacles_);
    if (ctrl_->try_update(time.seconds, m) != AIAUV_STATUS_OK) {
      std::fprintf(stderr, "[aiauv] update refused at t = %g s: %s\n", time.seconds,
                   ctrl_->message());
      return ros2::return_type::ERROR;
    }
    auto tau = ctrl_->command();
    auto f = ctrl_->thrust();
    for (std::size_t i = 0; i < n; ++i) commands_[i].set_value(tau[i]);
    for (std::size_t k = 0; k < f.size(); ++k) commands_[n + k].set_value(f[k]);
    return ros2::return_type::OK;
  }

  /// The obstacles as perception last gave them (a subscriber's callback, in ROS), in the
  /// scenario's order; copied into the preallocated buffer.
  void set_obstacles(std::span<const AiauvObstacleState> o) {
    std::copy_n(o.begin(), std::min(o.size(), obstacles_.size()), obstacles_.begin());
  }

  aiauv::Controller& controller() { return *ctrl_; }

private:
  std::optional<aiauv::Controller> ctrl_;
  std::vector<ros2::StateInterface> states_;
  std::vector<ros2::CommandInterface> commands_;
  std::vector<double> q_, qdot_;
  std::vector<AiauvObstacleState> obstacles_;
};

// ---- A stand-in hardware interface and controller manager ------------------------------------
int main(int argc, char** argv) {
  AiauvJointController::Params params;
  if (argc > 1) params.scenario = argv[1];
  const double seconds = argc > 2 ? std::atof(argv[2]) : 5.0;

  AiauvJointController c;
  if (c.on_configure(params) != ros2::CallbackReturn::SUCCESS) return 1;
  // The plant from the same ξ(0), so that this run is the one `aiauv run` makes at this rate.
  aiauv::Options o;
  o.controller_rate = params.update_rate;
  std::vector<double> xi0(c.controller().xi0().begin(), c.controller().xi0().end());
  o.xi0 = xi0;
  aiauv::Sim hw = params.scenario.ends_with(".toml") ? aiauv::Sim::from_file(params.scenario, o)
                                                      : aiauv::Sim::from_builtin(params.scenario, o);
  const std::size_t n = c.controller().n(), m = c.controller().thruster_count();
  std::vector<double> state_values(2 * n + 13), command_values(n + m);
  std::vector<ros2::StateInterface> states;
  std::vector<ros2::CommandInterface> commands;
  for (std::size_t i = 0; i < n; ++i)
    states.push_back({"joint" + std::to_string(i + 1) + "/position", &state_values[i]});
  for (std::size_t i = 0; i < n; ++i)
    states.push_back({"joint" + std::to_string(i + 1) + "/velocity", &state_values[n + i]});
  const char* base[13] = {"x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"};
  for (int k = 0; k < 13; ++k) states.push_back({std::string("base/") + base[k], &state_values[2 * n + k]});
  for (std::size_t i = 0; i < n; ++i)
    commands.push_back({"joint" + std::to_string(i + 1) + "/effort", &command_values[i]});
  for (std::size_t k = 0; k < m; ++k)
    commands.push_back({"thruster" + std::to_string(k + 1) + "/force", &command_values[n + k]});
  if (c.on_activate(states, commands) != ros2::CallbackReturn::SUCCESS) return 1;

  const double period = 1.0 / params.update_rate;
  const auto steps = static_cast<std::size_t>(std::llround(seconds / period));
  std::vector<double> zeros(n, 0.0);
  for (std::size_t k = 0; k < steps; ++k) {
    // read(): the hardware's state into the state interfaces.
    AiauvMeasurement meas = hw.measure();
    for (std::size_t i = 0; i < n; ++i) {
      state_values[i] = meas.q[i];
      state_values[n + i] = meas.qdot[i];
    }
    for (int j = 0; j < 3; ++j) state_values[2 * n + j] = meas.base_position[j];
    for (int j = 0; j < 4; ++j) state_values[2 * n + 3 + j] = meas.base_orientation[j];
    for (int j = 0; j < 6; ++j) state_values[2 * n + 7 + j] = meas.base_twist[j];
    c.set_obstacles({meas.obstacles, meas.obstacles_len});  // perception, here the simulator's
    if (c.update({static_cast<double>(k) * period}, {period}) != ros2::return_type::OK) return 1;
    // write(): the command interfaces to the hardware, held over the period.
    // (u_applied and w* only feed the plant's bookkeeping of the control effort.)
    auto u = c.controller().u_applied(), w = c.controller().w_star();
    AiauvHold h{command_values.data(), n, command_values.data() + n, m,
                u.data(),              n, w.data(),                  w.size()};
    if (aiauv_sim_hold(hw.handle(), &h) != AIAUV_STATUS_OK) {
      std::fprintf(stderr, "hold: %s\n", hw.message());
      return 1;
    }
    hw.advance(static_cast<double>(k + 1) * period);
  }
  double e = 0.0;
  for (double v : c.controller().error_state().first(n)) e += v * v;
  std::printf("[aiauv] %zu updates, t = %g s: |q - q_d| = %.3e rad, tau_1 = %.3f N m\n", steps,
              hw.time(), std::sqrt(e), command_values[0]);
  const AiauvFilterReport f = c.controller().filter_report();
  if (f.present)
    std::printf("[aiauv] safety filter at the last update: %zu active rows, |u_applied - u*| = %.3e\n",
                f.active_rows, f.change);
  c.on_deactivate();
  return 0;
}
