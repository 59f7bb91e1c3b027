#pragma once
// Simbody-free interface to the Simbody multibody backend. This header is compiled both as C++17
// (simbody_backend.cpp, the only file that includes <Simbody.h>: Simbody 3.7 headers do not build
// as C++20 with GCC 12) and as C++20, so it uses only the standard library and <Eigen/Core>.
// Frames: W = Ground = the robot base (root link), P = a parent body frame, J = a joint frame.
// Units: SI (kg, m, s, rad, N m).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace recede::sim::simbody {

/// Same type as recede::JointVector (checked in simbody_simulator.cpp).
using DofVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;

enum class MobilizerKind { kPin, kSlider };

/// One movable body with one degree of freedom; bodies are given parents first, and body k moves
/// joint coordinate k.
struct BodySpec {
  std::string name;  ///< for error messages
  int parent = -1;   ///< index of the parent body; -1 = Ground (the fixed robot base)
  MobilizerKind kind = MobilizerKind::kPin;
  Eigen::Matrix3d R_PJ = Eigen::Matrix3d::Identity();  ///< joint frame J in the parent body frame
  Eigen::Vector3d p_PJ = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();   ///< unit joint axis in J (= body frame)
  double mass_kg = 0.0;                                ///< > 0
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();     ///< centre of mass in the body frame [m]
  Eigen::Matrix3d inertia_com_B = Eigen::Matrix3d::Zero();  ///< about the CoM, body axes [kg m^2]
};

/// The integrators Simbody 3.7 offers (explicit ones; CPodes is left out: it keeps a multistep
/// history that the 1 kHz torque updates would invalidate).
enum class IntegratorKind {
  kRungeKuttaMerson,    ///< 4th order, error controlled (Simbody's default)
  kRungeKuttaFeldberg,  ///< 4(5), error controlled
  kRungeKutta3,         ///< 3rd order, error controlled
  kRungeKutta2,         ///< 2nd order, error controlled
  kVerlet,              ///< 2nd order velocity Verlet, error controlled
  kSemiExplicitEuler2,  ///< 1st/2nd order semi-explicit Euler, error controlled
  kExplicitEuler,       ///< 1st order, fixed step (max_step_s)
};

struct BackendOptions {
  Eigen::Vector3d gravity_W{0.0, 0.0, -9.81};  ///< [m/s^2]
  DofVector damping;                           ///< viscous joint damping [N m s/rad], >= 0
  IntegratorKind integrator = IntegratorKind::kRungeKuttaMerson;
  double accuracy = 1e-6;  ///< relative accuracy of error-controlled integrators
  /// Largest internal step [s]; 0 = no limit beyond the step interval (fixed-step integrators
  /// then use 1e-4 s).
  double max_step_s = 0.0;
};

enum class BackendStatus { kOk, kFailed };

/// A Simbody MultibodySystem (matter, gravity, damping, one discrete generalized force per joint)
/// and its integrator. Not thread safe; one per simulator.
class SimbodyBackend final {
 public:
  /// Builds the system. Throws std::invalid_argument naming the body for bad mass properties.
  SimbodyBackend(const std::vector<BodySpec>& bodies, const BackendOptions& options);
  ~SimbodyBackend();
  SimbodyBackend(const SimbodyBackend&) = delete;
  SimbodyBackend& operator=(const SimbodyBackend&) = delete;

  int dof() const noexcept;
  /// Sets q, qd at time t_s, the applied joint torques to tau, and restarts the integrator.
  void reset(const DofVector& q, const DofVector& qd, const DofVector& tau, double t_s);
  /// Holds the joint torques tau [N m] constant (zero-order hold) and integrates by dt_s.
  /// Never throws: kFailed (see error()) when the integrator fails.
  BackendStatus advance(const DofVector& tau, double dt_s) noexcept;
  /// Current state; qdd is the acceleration under the torques last applied.
  void read(DofVector& q, DofVector& qd, DofVector& qdd) const;
  double time_s() const;

  /// Generalized forces that balance gravity at the current q: g(q) (so tau = g holds still).
  void gravity_torque(DofVector& tau) const;
  /// Inverse dynamics at the current (q, qd): tau = M(q) qdd + c(q, qd) + g(q), no damping.
  void inverse_dynamics(const DofVector& qdd, DofVector& tau) const;
  /// Joint accelerations a = M(q)^-1 f [rad/s^2] that the generalized forces f [N m] alone would
  /// cause at the current q (O(n), no factorisation).
  void multiply_by_inverse_mass(const DofVector& f, DofVector& a) const;
  /// Kinetic + gravitational potential energy [J] at the current state.
  double energy() const;
  /// Joint-space mass matrix diagonal at the current q (for gain checks and documentation).
  DofVector mass_matrix_diagonal() const;
  const std::string& error() const noexcept;
  /// Internal integrator steps taken since reset.
  long internal_steps() const;
  /// Realizations (right-hand-side evaluations) since reset.
  long realizations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace recede::sim::simbody
