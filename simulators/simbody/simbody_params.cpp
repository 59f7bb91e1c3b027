#include "simbody_params.hpp"

#include <string>

namespace recede::sim {

ParamBinding<SimbodyParams> simbody_binding() {
  using O = SimbodyParams;
  return ParamBinding<O>()
      .choice(
          "command_mode", &O::command_mode,
          {"passive", "position", "position_velocity", "position_velocity_acceleration", "torque"},
          "joint-level controller: passive (no torque), position (PD on q_ref + gravity), "
          "position_velocity (PD on q_ref, qd_ref + gravity), position_velocity_acceleration "
          "(inverse dynamics of qdd_ref + PD), torque (the controller's Command::torque_Nm, "
          "passed through; still saturated at the effort and torque-rate limits)")
      .reals("kp_nm_per_rad", &O::kp_nm_per_rad, "N m/rad", 0.0, 1e6,
             "proportional gain per joint (1 entry = all joints)")
      .reals("kd_nm_s_per_rad", &O::kd_nm_s_per_rad, "N m s/rad", 0.0, 1e5,
             "derivative gain per joint (1 entry = all joints)")
      .reals("damping_nm_s_per_rad", &O::damping_nm_s_per_rad, "N m s/rad", 0.0, 1e5,
             "viscous joint damping (friction) per joint, not compensated by the controller")
      .reals("gravity_m_per_s2", &O::gravity_m_per_s2, "m/s^2", -1e3, 1e3,
             "gravity in the base frame", 3)
      .real("torque_rate_limit_nm_per_s", &O::torque_rate_limit_nm_per_s, "N m/s", 0.0, 1e9,
            "bound on the change of joint torque per second (Franka: 1000); 0 = none")
      .real("jerk_limit_fraction", &O::jerk_limit_fraction, "", 0.0, 10.0,
            "the torque change of one step may change each joint's acceleration by at most this "
            "fraction of its jerk limit times the step (|M^-1 dtau| <= f j_max dt; the change is "
            "scaled down uniformly, like the torque-rate limit); 0 = no bound")
      .boolean("report_statistics", &O::report_statistics,
               "append summary entries to the events (metrics.json simulator_events): "
               "peak_torque per joint, tracking_error_max and tracking_error_rms over the run")
      .choice("integrator", &O::integrator, integrator_names(),
              "Simbody integrator (error-controlled except explicit_euler)")
      .real("accuracy", &O::accuracy, "", 1e-12, 1e-1,
            "relative accuracy of error-controlled integrators")
      .real("max_step_s", &O::max_step_s, "s", 0.0, 1.0,
            "largest internal integration step; 0 = the control period (explicit_euler: 1e-4)")
      .real("limit_tolerance_rel", &O::limit_tolerance_rel, "", 0.0, 0.1,
            "relative tolerance before a limit violation is reported")
      .real("divergence_speed_factor", &O::divergence_speed_factor, "", 1.0, 1e6,
            "a joint speed above this multiple of its velocity limit stops the simulation");
}

ParamSchema simbody_schema() { return simbody_binding().schema(); }

SimbodyOptions simbody_options(const Params& p, const RobotModel& robot) {
  const SimbodyParams s = simbody_binding().bind(p);
  SimbodyOptions o = s;  // the fields a parameter sets as is
  o.mode = *command_mode_from_string(s.command_mode);
  const int n = robot.dof();
  auto vec = [&](const char* name, const std::vector<double>& v, bool used) {
    if (used && v.size() != 1 && static_cast<int>(v.size()) != n)
      p.fail(name, "needs " + std::to_string(n) + " entries (one per joint of robot '" +
                       robot.name() + "') or 1, got " + std::to_string(v.size()));
    JointVector out = v.size() == 1 ? JointVector::Constant(n, v[0]) : JointVector::Zero(n);
    if (static_cast<int>(v.size()) == n)
      for (int i = 0; i < n; ++i) out[i] = v[static_cast<std::size_t>(i)];
    return out;
  };
  const bool gains = o.mode != CommandMode::kPassive && o.mode != CommandMode::kTorque;
  o.kp = vec("kp_nm_per_rad", s.kp_nm_per_rad, gains);
  o.kd = vec("kd_nm_s_per_rad", s.kd_nm_s_per_rad, gains);
  o.damping = vec("damping_nm_s_per_rad", s.damping_nm_s_per_rad, true);
  const std::vector<double>& g = s.gravity_m_per_s2;
  o.gravity_W = Eigen::Vector3d(g[0], g[1], g[2]);
  return o;
}

}  // namespace recede::sim
