#pragma once
/// @file Many vehicles at once: BatchLoop steps N closed loops of one case in lock-step, each
/// vehicle its own ClosedLoop of its own scenario draw, on a oneTBB arena. One step() takes an
/// (N, 4) array of actions (or none: the scenario's own guidance and controller fly), steps
/// every vehicle that is not done in parallel and writes what it shows into preallocated
/// (N, ...) arrays, row-major: no allocation per step, no per-vehicle object for the caller.
///
/// Vehicle i's trajectory equals that of a ClosedLoop of vehicle_scenario(i) driven by the
/// same commands, bit for bit (tests/sim/test_batch_loop.cpp): the batch adds no arithmetic
/// of its own to the loop, it only schedules the loops and copies their results.
///
/// Actions (ActionMode) replace a part of the loop by a command of the caller's, held over the
/// control period (zero-order hold):
///   - motor_speeds [rad/s] x4: the controller's command is u_cmd = M w^2 (eq. 55), so the
///     case's allocator applies the speeds (up to the rounding of M^-1 M);
///   - thrust_torque [N, N m x3]: u_cmd itself, through the case's allocator;
///   - thrust_body_rates [N, rad/s x3]: the collective thrust and a body-rate loop
///     tau = J K_r (omega_c - omega) + omega x J omega (rate_gain_1_s = K_r);
///   - velocity [m/s] x3 (4th column ignored): the guidance's velocity command, flown by the
///     scenario's controller.
/// An action outside its bounds (action_bounds()) is clipped to them or ends that vehicle
/// with outcome diverged (InvalidAction); a NaN ends that vehicle diverged under either rule.
/// Either way the other vehicles are not touched.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "awquad/math/rotation.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/sim/scenario.hpp"

namespace awquad::sim {

/// What a BatchLoop's actions command (see the file comment).
enum class ActionMode { None, MotorSpeeds, ThrustTorque, ThrustBodyRates, Velocity };
/// What becomes of an action outside its bounds.
enum class InvalidAction { Clip, Diverge };

const char* to_string(ActionMode m);
const char* to_string(InvalidAction r);
/// Parses "none", "motor_speeds", "thrust_torque", "thrust_body_rates", "velocity"; throws
/// InputError naming `key` and the choices otherwise.
ActionMode parse_action_mode(const std::string& text, const char* key = "action");
/// Parses "clip", "diverge"; throws InputError naming `key` otherwise.
InvalidAction parse_invalid_action(const std::string& text, const char* key = "invalid_action");

/// The columns of every action row.
inline constexpr int kActionColumns = 4;

/// Per-column bounds of an action row [the mode's units] for the vehicle of sc.
struct ActionBounds {
  Vec4 low = Vec4::Zero();
  Vec4 high = Vec4::Zero();
};
/// motor_speeds: [0, w_max]; thrust_torque: the range of M s over s in [0, w_max^2]^4 per
/// channel (eq. 55); thrust_body_rates: thrust as thrust_torque, rates +-simulation.max_rate;
/// velocity: +-simulation.max_speed per axis (4th column: 0 .. 0); none: all zero.
ActionBounds action_bounds(ActionMode mode, const Scenario& sc);

/// A start state for one vehicle [SI, W z down]; unset parts take the scenario's
/// ([mission] start, start_velocity, start_euler, start_rates; rotors at hover).
struct StartState {
  std::optional<Vec3> p_W;
  std::optional<Vec3> v_W;
  std::optional<Quat> q_WB;
  std::optional<Vec3> omega_B;
  std::optional<RotorVec> w_rad_s;  ///< rotor speeds [rad/s] (the vehicle's N, entries N.. zero)
};

struct BatchOptions {
  std::size_t vehicles = 1;  ///< N
  /// Unset: every vehicle flies the scenario's own random draws (its [turbulence], [noise.*]
  /// seeds). Set: vehicle i's seeds are item_seed(seed, 3 i + j) (math/random.hpp)
  /// (vehicle_scenario()).
  std::optional<std::uint64_t> seed;
  ActionMode action = ActionMode::None;
  InvalidAction invalid_action = InvalidAction::Clip;
  Vec3 rate_gain_1_s{20.0, 20.0, 10.0};  ///< K_r of thrust_body_rates [1/s]
  int jobs = 0;                          ///< threads (0: all cores)
  /// When set, N x batch_vehicle_bytes() is checked against it before anything is allocated
  /// (the callers pass io::memory_budget_bytes()) [bytes].
  std::optional<std::uint64_t> memory_budget_bytes;
  /// Throws InputError naming the field, its value and the range.
  void validate() const;
};

/// The largest N a batch takes (a bound on hostile input, far above the memory budget's).
inline constexpr std::size_t kMaxBatchVehicles = std::size_t{1} << 24;
/// Bytes one vehicle of a batch holds [bytes]: its ClosedLoop (scenario copy, world, sensor
/// work arrays: rays x kSensorBytesPerRay + obstacles x kWorldBytesPerObstacle of the run
/// layer's estimate) plus kBatchVehicleFixedBytes (the loop's fixed state and the output rows;
/// measured: 99 KiB a vehicle in all on the bench scene's 504 rays and one obstacle, of which
/// about 47 KiB is this fixed part, counted as 64 KiB).
inline constexpr std::uint64_t kBatchVehicleFixedBytes = std::uint64_t{64} << 10;
std::uint64_t batch_vehicle_bytes(const Scenario& sc);

/// Vehicle i's scenario: sc, with its random generators' seeds drawn from `seed` when set.
Scenario vehicle_scenario(const Scenario& sc, const std::optional<std::uint64_t>& seed,
                          std::size_t i);

/// The scenario a batch vehicle starts from, resolved: s's set parts, else sc's.
model::RigidBodyState start_state_of(const Scenario& sc, const StartState& s);

class BatchLoop {
 public:
  /// sc must be validated and its gains resolved. Throws InputError for bad options and, before
  /// allocating anything, when N x batch_vehicle_bytes(sc) exceeds io::memory_budget_bytes()
  /// (the message gives the size needed and the budget).
  BatchLoop(const Scenario& sc, const CaseSpec& cs, const BatchOptions& opt);
  ~BatchLoop();
  BatchLoop(const BatchLoop&) = delete;
  BatchLoop& operator=(const BatchLoop&) = delete;

  std::size_t size() const { return n_; }
  const BatchOptions& options() const { return opt_; }
  const ActionBounds& bounds() const { return bounds_; }
  const Scenario& vehicle_scenario(std::size_t i) const;

  /// Every vehicle back to its scenario's start (or start[i] when given: size() entries).
  void reset(const StartState* start = nullptr);
  /// The vehicles with mask[i] != 0 back to their start (start[i] when given), the others
  /// untouched; the outputs of the reset vehicles show their start.
  void reset_masked(const std::uint8_t* mask, const StartState* start = nullptr);
  /// One control period of every vehicle not done (and, when `active` is given, active[i] !=
  /// 0), in parallel. actions: N x 4 row-major doubles (the mode's units), or nullptr for
  /// ActionMode::None (required otherwise); the rows of skipped vehicles are not read.
  void step(const double* actions, const std::uint8_t* active = nullptr);
  /// steps control periods with the actions held (zero-order hold over all of them), each
  /// vehicle stepping on while its cache is warm: the vehicles' trajectories are those of
  /// `steps` calls of step(actions, active), bit for bit, at a lower cost per vehicle-step
  /// for many vehicles (docs/performance.md). A vehicle stops early when it is done.
  void step_n(long steps, const double* actions, const std::uint8_t* active = nullptr);

  // ---- The outputs, row-major, valid until the next reset or step ----
  static constexpr int kStateColumns = 13;  ///< p_W (3), v_W (3), q_WB (w, x, y, z), omega_B (3)
  const double* state() const { return state_.data(); }     ///< N x 13, at time()
  const double* rotor_speeds() const { return w_.data(); }  ///< N x 4 w_app [rad/s], last step
  const double* u_app() const { return u_app_.data(); }     ///< N x 4 [N, N m], last step
  const double* time_s() const { return t_.data(); }        ///< N: time of state() [s]
  const double* clearance_m() const { return clearance_.data(); }    ///< N, at the last step
  const double* goal_distance_m() const { return goal_.data(); }     ///< N, at the last step
  const std::int64_t* steps_taken() const { return steps_.data(); }  ///< N
  const std::uint8_t* done() const { return done_.data(); }          ///< N: 1 when done
  const std::uint8_t* saturated() const { return sat_.data(); }      ///< N: a rotor clipped
  const std::uint8_t* clipped() const { return clipped_.data(); }    ///< N: the action was clipped
  const std::uint8_t* arrived() const { return arrived_.data(); }    ///< N: goal reached
  /// N: Outcome of each vehicle (as an integer, static_cast<int>(Outcome)).
  const std::int8_t* outcome() const { return outcome_.data(); }
  /// Vehicle i's loop (its state, last step, metrics).
  const ClosedLoop& loop(std::size_t i) const;

 private:
  struct Vehicle;
  void reset_one(std::size_t i, const StartState* start);
  void publish(std::size_t i);
  void step_one(std::size_t i, const double* action);
  std::size_t n_ = 0;
  BatchOptions opt_;
  ActionBounds bounds_;
  std::vector<std::unique_ptr<Vehicle>> v_;
  std::vector<double> state_, w_, u_app_, t_, clearance_, goal_;
  std::vector<std::int64_t> steps_;
  std::vector<std::uint8_t> done_, sat_, clipped_, arrived_;
  std::vector<std::int8_t> outcome_;
  struct Arena;
  std::unique_ptr<Arena> arena_;
};

}  // namespace awquad::sim
