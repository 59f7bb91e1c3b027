#include "simbody_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <Eigen/Eigenvalues>

#include <recede/error.hpp>

#include "simbody_backend.hpp"

namespace recede::sim {

static_assert(std::is_same_v<simbody::DofVector, JointVector>,
              "simbody_backend.hpp's DofVector must be recede::JointVector");

namespace {

struct ModeName {
  const char* name;
  CommandMode mode;
};
constexpr ModeName kModes[] = {
    {"passive", CommandMode::kPassive},
    {"position", CommandMode::kPosition},
    {"position_velocity", CommandMode::kPositionVelocity},
    {"position_velocity_acceleration", CommandMode::kPositionVelocityAcceleration},
    {"torque", CommandMode::kTorque},
};

struct IntegratorName {
  const char* name;
  simbody::IntegratorKind kind;
};
constexpr IntegratorName kIntegrators[] = {
    {"rkmerson", simbody::IntegratorKind::kRungeKuttaMerson},
    {"rkfeldberg", simbody::IntegratorKind::kRungeKuttaFeldberg},
    {"rk3", simbody::IntegratorKind::kRungeKutta3},
    {"rk2", simbody::IntegratorKind::kRungeKutta2},
    {"verlet", simbody::IntegratorKind::kVerlet},
    {"semi_explicit_euler2", simbody::IntegratorKind::kSemiExplicitEuler2},
    {"explicit_euler", simbody::IntegratorKind::kExplicitEuler},
};

enum EventBit : unsigned {
  kPositionBit = 1,
  kVelocityBit = 2,
  kAccelerationBit = 4,
  kTorqueBit = 8,
  kTorqueRateBit = 16,
  kJerkBit = 32
};

unsigned bit_of(const char* kind) {
  const std::string k(kind);
  if (k == "position_limit") return kPositionBit;
  if (k == "velocity_limit") return kVelocityBit;
  if (k == "acceleration_limit") return kAccelerationBit;
  if (k == "torque_limit") return kTorqueBit;
  if (k == "jerk_limit") return kJerkBit;
  return kTorqueRateBit;
}

struct PointMass {
  double m;
  Eigen::Vector3d c;  // in the body frame
  Eigen::Matrix3d I;  // about c, body axes
};

// Checks one link's inertia: symmetric positive semi-definite with principal moments obeying the
// triangle inequality (a physical rigid body).
void check_inertia(const Link& link, const SourceMark& mark) {
  const Eigen::Matrix3d& I = link.inertial.inertia_com;
  if (!I.allFinite()) throw ConfigError("link '" + link.name + "' has a non-finite inertia", mark);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (I + I.transpose()));
  const Eigen::Vector3d l = es.eigenvalues();  // ascending
  const double scale = std::max(l.cwiseAbs().maxCoeff(), 1e-300);
  if (l[0] < -1e-9 * scale)
    throw ConfigError("link '" + link.name +
                          "' has an inertia that is not positive semi-definite "
                          "(principal moment " +
                          std::to_string(l[0]) + " kg m^2)",
                      mark);
  if (l[0] + l[1] < l[2] * (1 - 1e-9))
    throw ConfigError("link '" + link.name +
                          "' has principal moments of inertia that violate the "
                          "triangle inequality (" +
                          std::to_string(l[0]) + " + " + std::to_string(l[1]) + " < " +
                          std::to_string(l[2]) + " kg m^2)",
                      mark);
}

std::vector<simbody::BodySpec> make_bodies(const RobotModel& robot) {
  const auto& links = robot.links();
  const std::string file = robot.urdf_path().string();
  std::vector<int> body_of(links.size(), -1);
  std::vector<Pose> X_BL(links.size());  // link frame in its body's frame
  std::vector<simbody::BodySpec> bodies;
  std::vector<std::vector<PointMass>> parts;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Link& link = links[i];
    const SourceMark mark{file, link.urdf_line, 0};
    if (link.parent < 0) {
      body_of[i] = -1;  // the root link is the fixed base (Ground)
    } else if (link.joint_type == JointType::kFixed) {
      const auto p = static_cast<std::size_t>(link.parent);
      body_of[i] = body_of[p];
      X_BL[i] = X_BL[p] * link.X_PJ;
    } else {
      const auto p = static_cast<std::size_t>(link.parent);
      if (link.dof_index != static_cast<int>(bodies.size()))
        throw std::logic_error("simbody: moving links are not in joint order");
      if (!link.inertial.present)
        throw ConfigError(
            "link '" + link.name + "' (moved by joint '" + link.joint_name +
                "') has no <inertial>: the simbody simulator needs the mass and inertia "
                "of every moving link",
            mark);
      if (!(link.inertial.mass_kg > 0))
        throw ConfigError("link '" + link.name + "' (moved by joint '" + link.joint_name +
                              "') has mass " + std::to_string(link.inertial.mass_kg) +
                              " kg: moving links need a positive mass",
                          mark);
      simbody::BodySpec b;
      b.name = link.name;
      b.parent = body_of[p];
      b.kind = link.joint_type == JointType::kRevolute ? simbody::MobilizerKind::kPin
                                                       : simbody::MobilizerKind::kSlider;
      const Pose X_PJ = X_BL[p] * link.X_PJ;
      b.R_PJ = X_PJ.R;
      b.p_PJ = X_PJ.p;
      b.axis_J = link.axis;
      body_of[i] = static_cast<int>(bodies.size());
      bodies.push_back(std::move(b));
      parts.emplace_back();
    }
    if (link.inertial.present) {
      if (!(link.inertial.mass_kg >= 0) || !std::isfinite(link.inertial.mass_kg))
        throw ConfigError("link '" + link.name + "' has a negative or non-finite mass", mark);
      check_inertia(link, mark);
      if (body_of[i] >= 0 && link.inertial.mass_kg > 0) {
        const Pose& X = X_BL[i];
        parts[static_cast<std::size_t>(body_of[i])].push_back(
            {link.inertial.mass_kg, X * link.inertial.com_L,
             X.R * link.inertial.inertia_com * X.R.transpose()});
      }
    }
  }
  // Composite mass properties of each body (its moving link plus links fixed to it).
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    double m = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const PointMass& pm : parts[k]) {
      m += pm.m;
      c += pm.m * pm.c;
    }
    c /= m;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (const PointMass& pm : parts[k]) {
      const Eigen::Vector3d d = pm.c - c;
      I += pm.I + pm.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    bodies[k].mass_kg = m;
    bodies[k].com_B = c;
    bodies[k].inertia_com_B = I;
  }
  return bodies;
}

}  // namespace

const CommandMode* command_mode_from_string(const std::string& name) {
  for (const auto& m : kModes)
    if (name == m.name) return &m.mode;
  return nullptr;
}

const std::vector<std::string>& integrator_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& i : kIntegrators) v.emplace_back(i.name);
    return v;
  }();
  return names;
}

SimbodySimulator::SimbodySimulator(const RobotModel& robot, SimbodyOptions options)
    : limits_(robot.limits()), options_(std::move(options)) {
  const int n = robot.dof();
  auto sized = [n](JointVector& v, const char* what) {
    if (v.size() == 1) v = JointVector::Constant(n, v[0]);
    if (v.size() != n)
      throw std::invalid_argument(std::string("simbody: ") + what + " needs " + std::to_string(n) +
                                  " entries (one per joint) or 1, got " + std::to_string(v.size()));
  };
  if (options_.damping.size() == 0) options_.damping = JointVector::Zero(n);
  sized(options_.damping, "damping");
  if (options_.mode == CommandMode::kPassive || options_.mode == CommandMode::kTorque) {
    options_.kp = JointVector::Zero(n);
    options_.kd = JointVector::Zero(n);
  }
  sized(options_.kp, "kp");
  sized(options_.kd, "kd");
  simbody::BackendOptions bo;
  bo.gravity_W = options_.gravity_W;
  bo.damping = options_.damping;
  bo.accuracy = options_.accuracy;
  bo.max_step_s = options_.max_step_s;
  bool found = false;
  for (const auto& i : kIntegrators)
    if (options_.integrator == i.name) {
      bo.integrator = i.kind;
      found = true;
    }
  if (!found)
    throw std::invalid_argument("simbody: unknown integrator '" + options_.integrator + "'");
  backend_ = std::make_unique<simbody::SimbodyBackend>(make_bodies(robot), bo);
  reset(
      JointState::at_rest(JointVector::Zero(n).cwiseMax(limits_.lower()).cwiseMin(limits_.upper())),
      0.0);
}

SimbodySimulator::~SimbodySimulator() = default;

void SimbodySimulator::control(const Command& c, JointVector& tau) const {
  switch (options_.mode) {
    case CommandMode::kPassive:
      tau.setZero(x_.q.size());
      return;
    case CommandMode::kPosition:
      backend_->gravity_torque(tau);
      tau += options_.kp.cwiseProduct(c.q_ref - x_.q) - options_.kd.cwiseProduct(x_.qd);
      return;
    case CommandMode::kPositionVelocity:
      backend_->gravity_torque(tau);
      tau += options_.kp.cwiseProduct(c.q_ref - x_.q) + options_.kd.cwiseProduct(c.qd_ref - x_.qd);
      return;
    case CommandMode::kPositionVelocityAcceleration:
      backend_->inverse_dynamics(c.qdd_ref, tau);
      tau += options_.kp.cwiseProduct(c.q_ref - x_.q) + options_.kd.cwiseProduct(c.qd_ref - x_.qd);
      return;
    case CommandMode::kTorque:
      tau = c.torque_Nm;
      return;
  }
}

void SimbodySimulator::reset(const JointState& x0, double t0_s) {
  const int n = limits_.dof();
  if (x0.q.size() != n || x0.qd.size() != n)
    throw std::invalid_argument("simbody: the initial state has the wrong number of joints");
  if (!x0.q.allFinite() || !x0.qd.allFinite())
    throw std::invalid_argument("simbody: the initial state is not finite");
  x_.q = x0.q;
  x_.qd = x0.qd;
  x_.qdd = JointVector::Zero(n);
  t_ = t0_s;
  const JointVector zero = JointVector::Zero(n);
  backend_->reset(x_.q, x_.qd, zero, t0_s);
  // Torque before t0: what the controller would apply to hold x0 (saturated); in torque mode the
  // gravity torque, which a torque-commanding controller needs to hold x0.
  if (options_.mode == CommandMode::kTorque)
    backend_->gravity_torque(tau_);
  else
    control(
        Command{
            .jerk_begin = zero, .jerk_end = zero, .q_ref = x0.q, .qd_ref = x0.qd, .qdd_ref = zero},
        tau_);
  tau_ = tau_.cwiseMax(-limits_.effort()).cwiseMin(limits_.effort());
  backend_->reset(x_.q, x_.qd, tau_, t0_s);
  backend_->read(x_.q, x_.qd, x_.qdd);
  jerk_ = zero;
  tau_desired_ = tau_;
  diverged_ = false;
  divergence_reason_.clear();
  events_.clear();
  peak_torque_ = tau_.cwiseAbs();
  tracking_max_ = tracking_sum_sq_ = 0.0;
  tracking_samples_ = 0;
  reported_.assign(static_cast<std::size_t>(n), 0u);
}

void SimbodySimulator::report(const char* kind, int joint, double value, double limit, double t) {
  auto& seen = reported_[static_cast<std::size_t>(joint)];
  const unsigned bit = bit_of(kind);
  if (seen & bit) return;
  seen |= bit;
  events_.push_back({t, kind, joint, value, limit});
}

void SimbodySimulator::diverge(const std::string& why) {
  diverged_ = true;
  divergence_reason_ = why;
  events_.push_back({t_, "divergence", -1, std::nan(""), 0.0});
}

void SimbodySimulator::step(const Command& command, double dt_s) {
  const int n = limits_.dof();
  const bool passive = options_.mode == CommandMode::kPassive;
  const bool torque_mode = options_.mode == CommandMode::kTorque;
  const bool tracks = !passive && !torque_mode;  // the mode uses q_ref / qd_ref / qdd_ref
  if (!(dt_s > 0) || (tracks && (command.q_ref.size() != n || command.qd_ref.size() != n ||
                                 command.qdd_ref.size() != n)))
    throw std::invalid_argument(
        "simbody: bad step (dt must be > 0, references sized to the robot)");
  if (torque_mode && command.torque_Nm.size() != n)
    throw PluginError(
        "simulator 'simbody': command_mode 'torque' needs a controller that commands "
        "joint torque (Command::torque_Nm, " +
        std::to_string(n) + " entries); the controller sent " +
        std::to_string(command.torque_Nm.size()) +
        " (use position_velocity_acceleration for reference-tracking controllers)");
  if (diverged_) {  // frozen after divergence: time passes, nothing moves
    t_ += dt_s;
    jerk_.setZero(n);
    return;
  }
  if ((tracks && (!command.q_ref.allFinite() || !command.qd_ref.allFinite() ||
                  !command.qdd_ref.allFinite())) ||
      (torque_mode && !command.torque_Nm.allFinite())) {
    diverge("non-finite command");
    t_ += dt_s;
    return;
  }
  control(command, tau_desired_);
  JointVector& tau = tau_desired_;
  for (int i = 0; i < n; ++i) {
    const double e = limits_.effort()[i];
    if (std::abs(tau[i]) > e) {
      report("torque_limit", i, tau[i], e, t_);
      tau[i] = std::clamp(tau[i], -e, e);
    }
  }
  // Scale the torque change uniformly: clipping joints one by one would turn the torque change,
  // and near q2 = 0 (axes 1 and 3 aligned) the turned part drives the light anti-phase mode of
  // joints 1 and 3 (M ~ 0.02 kg m^2): the acceleration then jumps by rad/s^2 per step (jerk of
  // thousands of rad/s^3). tau_ and tau are both within the effort limits, so their blend is.
  dtau_ = tau - tau_;
  double scale = 1.0;
  const double r = options_.torque_rate_limit_nm_per_s;
  if (r > 0)
    for (int i = 0; i < n; ++i)
      if (std::abs(dtau_[i]) > r * dt_s) {
        report("torque_rate_limit", i, dtau_[i] / dt_s, r, t_);
        scale = std::min(scale, r * dt_s / std::abs(dtau_[i]));
      }
  const double f = options_.jerk_limit_fraction;
  if (f > 0) {
    backend_->multiply_by_inverse_mass(dtau_, dqdd_);
    for (int i = 0; i < n; ++i) {
      const double bound = f * limits_.jerk()[i] * dt_s;
      if (std::abs(dqdd_[i]) > bound) {
        report("jerk_limit", i, dqdd_[i] / dt_s, limits_.jerk()[i], t_);
        scale = std::min(scale, bound / std::abs(dqdd_[i]));
      }
    }
  }
  if (scale < 1.0) tau = tau_ + scale * dtau_;
  tau_ = tau;
  if (backend_->advance(tau_, dt_s) != simbody::BackendStatus::kOk) {
    diverge("integrator failed: " + backend_->error());
    t_ += dt_s;
    return;
  }
  JointState x;
  backend_->read(x.q, x.qd, x.qdd);
  t_ += dt_s;
  if (!x.q.allFinite() || !x.qd.allFinite() || !x.qdd.allFinite()) {
    diverge("non-finite state");
    return;
  }
  for (int i = 0; i < n; ++i) {
    const double vmax = options_.divergence_speed_factor * limits_.velocity()[i];
    if (std::abs(x.qd[i]) > vmax) {
      diverge("joint " + std::to_string(i) + " speed " + std::to_string(x.qd[i]) +
              " rad/s exceeds " + std::to_string(options_.divergence_speed_factor) +
              " x its limit");
      events_.back().joint = i;
      events_.back().value = x.qd[i];
      events_.back().limit = vmax;
      return;
    }
  }
  jerk_ = (x.qdd - x_.qdd) / dt_s;
  x_ = x;
  peak_torque_ = peak_torque_.cwiseMax(tau_.cwiseAbs());
  if (tracks) {
    const JointVector e = command.q_ref - x_.q;
    tracking_max_ = std::max(tracking_max_, e.cwiseAbs().maxCoeff());
    tracking_sum_sq_ += e.squaredNorm();
    tracking_samples_ += n;
  }
  const double tol = options_.limit_tolerance_rel;
  for (int i = 0; i < n; ++i) {
    const double range = limits_.upper()[i] - limits_.lower()[i];
    if (x_.q[i] > limits_.upper()[i] + tol * range)
      report("position_limit", i, x_.q[i], limits_.upper()[i], t_);
    if (x_.q[i] < limits_.lower()[i] - tol * range)
      report("position_limit", i, x_.q[i], limits_.lower()[i], t_);
    if (std::abs(x_.qd[i]) > limits_.velocity()[i] * (1 + tol))
      report("velocity_limit", i, x_.qd[i], limits_.velocity()[i], t_);
    if (std::abs(x_.qdd[i]) > limits_.acceleration()[i] * (1 + tol))
      report("acceleration_limit", i, x_.qdd[i], limits_.acceleration()[i], t_);
  }
}

const std::vector<SimEvent>& SimbodySimulator::events() const {
  if (!options_.report_statistics) return events_;
  events_with_stats_ = events_;
  for (int i = 0; i < limits_.dof(); ++i)
    events_with_stats_.push_back({t_, "peak_torque", i, peak_torque_[i], limits_.effort()[i]});
  const double rms = tracking_samples_ > 0
                         ? std::sqrt(tracking_sum_sq_ / static_cast<double>(tracking_samples_))
                         : 0.0;
  events_with_stats_.push_back({t_, "tracking_error_max", -1, tracking_max_, 0.0});
  events_with_stats_.push_back({t_, "tracking_error_rms", -1, rms, 0.0});
  return events_with_stats_;
}

double SimbodySimulator::energy() const { return backend_->energy(); }

JointVector SimbodySimulator::mass_matrix_diagonal() const {
  return backend_->mass_matrix_diagonal();
}

long SimbodySimulator::internal_steps() const { return backend_->internal_steps(); }

long SimbodySimulator::realizations() const { return backend_->realizations(); }

}  // namespace recede::sim
