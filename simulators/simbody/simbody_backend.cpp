// Simbody backend: the only translation unit that includes <Simbody.h>. Compiled as C++17 (see
// simbody_backend.hpp).
#include "simbody_backend.hpp"

#include <cmath>
#include <stdexcept>

#include <Simbody.h>

namespace recede::sim::simbody {

namespace {

SimTK::Vec3 to_vec3(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }

SimTK::Mat33 to_mat33(const Eigen::Matrix3d& m) {
  return SimTK::Mat33(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1),
                      m(2, 2));
}

std::unique_ptr<SimTK::Integrator> make_integrator(IntegratorKind kind,
                                                   const SimTK::MultibodySystem& system) {
  switch (kind) {
    case IntegratorKind::kRungeKuttaMerson:
      return std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
    case IntegratorKind::kRungeKuttaFeldberg:
      return std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(system);
    case IntegratorKind::kRungeKutta3:
      return std::make_unique<SimTK::RungeKutta3Integrator>(system);
    case IntegratorKind::kRungeKutta2:
      return std::make_unique<SimTK::RungeKutta2Integrator>(system);
    case IntegratorKind::kVerlet:
      return std::make_unique<SimTK::VerletIntegrator>(system);
    case IntegratorKind::kSemiExplicitEuler2:
      return std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
    case IntegratorKind::kExplicitEuler:
      return std::make_unique<SimTK::ExplicitEulerIntegrator>(system);
  }
  throw std::invalid_argument("simbody: unknown integrator");
}

}  // namespace

struct SimbodyBackend::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity;
  SimTK::Force::DiscreteForces applied;
  std::vector<SimTK::MobilizedBody> mobods;  // body k moves coordinate k
  std::vector<int> u_index;                  // system U index of coordinate k
  std::unique_ptr<SimTK::Integrator> integrator;
  BackendOptions options;
  int n = 0;
  // Preallocated work vectors.
  SimTK::Vector tau_u, zero_u, udot_u, work_u, minv_in, minv_out;
  SimTK::Vector_<SimTK::SpatialVec> zero_body;
  std::string error;

  const SimTK::State& state() const { return integrator->getState(); }
};

SimbodyBackend::SimbodyBackend(const std::vector<BodySpec>& bodies, const BackendOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  m.n = static_cast<int>(bodies.size());
  if (m.n == 0) throw std::invalid_argument("simbody: the robot has no movable body");
  if (m.options.damping.size() != m.n)
    throw std::invalid_argument("simbody: damping needs one entry per joint");
  m.gravity = SimTK::Force::Gravity(m.forces, m.matter, to_vec3(options.gravity_W));
  m.applied = SimTK::Force::DiscreteForces(m.forces, m.matter);
  for (int k = 0; k < m.n; ++k) {
    const BodySpec& b = bodies[static_cast<std::size_t>(k)];
    if (b.parent >= k)
      throw std::invalid_argument("simbody: body '" + b.name + "' precedes its parent");
    if (!(b.mass_kg > 0) || !std::isfinite(b.mass_kg))
      throw std::invalid_argument("simbody: body '" + b.name + "' needs a positive mass");
    const SimTK::Vec3 com = to_vec3(b.com_B);
    const SimTK::Inertia I_com(to_mat33(0.5 * (b.inertia_com_B + b.inertia_com_B.transpose())));
    const SimTK::Inertia I_origin = I_com.shiftFromMassCenter(com, b.mass_kg);
    const SimTK::Body::Rigid body(SimTK::MassProperties(b.mass_kg, com, I_origin));
    const SimTK::UnitVec3 axis(to_vec3(b.axis_J));
    // Mobilizer frames: F on the parent at the joint frame, turned so that its z (Pin) or x
    // (Slider) is the joint axis; M on the child (whose frame is J at q = 0) turned the same way,
    // so X_PB(q=0) = X_PJ and q rotates/translates about/along the URDF axis.
    const SimTK::Rotation R_JA(axis, SimTK::CoordinateAxis(b.kind == MobilizerKind::kPin ? 2 : 0));
    const SimTK::Transform X_PJ(SimTK::Rotation(to_mat33(b.R_PJ)), to_vec3(b.p_PJ));
    const SimTK::Transform X_PF = X_PJ * SimTK::Transform(R_JA);
    const SimTK::Transform X_BM(R_JA);
    SimTK::MobilizedBody& parent =
        b.parent < 0 ? m.matter.updGround() : m.mobods[static_cast<std::size_t>(b.parent)];
    if (b.kind == MobilizerKind::kPin)
      m.mobods.push_back(SimTK::MobilizedBody::Pin(parent, X_PF, body, X_BM));
    else
      m.mobods.push_back(SimTK::MobilizedBody::Slider(parent, X_PF, body, X_BM));
    if (options.damping[k] > 0)
      SimTK::Force::MobilityLinearDamper(m.forces, m.mobods.back(), SimTK::MobilizerUIndex(0),
                                         options.damping[k]);
  }
  m.system.realizeTopology();
  SimTK::State s = m.system.getDefaultState();
  m.system.realizeModel(s);
  for (int k = 0; k < m.n; ++k)
    m.u_index.push_back(static_cast<int>(m.mobods[static_cast<std::size_t>(k)].getFirstUIndex(s)));
  m.tau_u.resize(s.getNU());
  m.zero_u.resize(s.getNU());
  m.udot_u.resize(s.getNU());
  m.work_u.resize(s.getNU());
  m.minv_in.resize(s.getNU());
  m.minv_out.resize(s.getNU());
  m.tau_u = 0;
  m.zero_u = 0;
  m.zero_body.resize(m.matter.getNumBodies());
  m.zero_body = SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0));
  m.integrator = make_integrator(options.integrator, m.system);
  m.integrator->setAllowInterpolation(false);  // land exactly on every control period
  m.integrator->setProjectInterpolatedStates(false);
  if (m.integrator->methodHasErrorControl()) {
    m.integrator->setAccuracy(options.accuracy);
    if (options.max_step_s > 0) m.integrator->setMaximumStepSize(options.max_step_s);
  } else {
    m.integrator->setFixedStepSize(options.max_step_s > 0 ? options.max_step_s : 1e-4);
  }
  m.integrator->setInternalStepLimit(100000);
  m.integrator->initialize(s);
}

SimbodyBackend::~SimbodyBackend() = default;

int SimbodyBackend::dof() const noexcept { return impl_->n; }

void SimbodyBackend::reset(const DofVector& q, const DofVector& qd, const DofVector& tau,
                           double t_s) {
  Impl& m = *impl_;
  if (q.size() != m.n || qd.size() != m.n || tau.size() != m.n)
    throw std::invalid_argument("simbody: reset needs one entry per joint");
  SimTK::State s = m.system.getDefaultState();
  m.system.realizeModel(s);
  s.setTime(t_s);
  for (int k = 0; k < m.n; ++k) {
    m.mobods[static_cast<std::size_t>(k)].setOneQ(s, 0, q[k]);
    m.mobods[static_cast<std::size_t>(k)].setOneU(s, 0, qd[k]);
    m.tau_u[m.u_index[static_cast<std::size_t>(k)]] = tau[k];
  }
  m.applied.setAllMobilityForces(s, m.tau_u);
  m.integrator->initialize(s);
  m.system.realize(m.state(), SimTK::Stage::Acceleration);
  m.error.clear();
}

BackendStatus SimbodyBackend::advance(const DofVector& tau, double dt_s) noexcept {
  Impl& m = *impl_;
  try {
    SimTK::State& s = m.integrator->updAdvancedState();
    for (int k = 0; k < m.n; ++k) m.tau_u[m.u_index[static_cast<std::size_t>(k)]] = tau[k];
    m.applied.setAllMobilityForces(s, m.tau_u);  // invalidates Dynamics: derivatives recomputed
    const double t_end = s.getTime() + dt_s;
    for (int guard = 0; m.integrator->getTime() < t_end; ++guard) {
      if (guard > 100) {
        m.error = "the integrator made no progress to t = " + std::to_string(t_end) + " s";
        return BackendStatus::kFailed;
      }
      const auto status = m.integrator->stepTo(t_end);
      if (status == SimTK::Integrator::EndOfSimulation) {
        m.error = "the integrator ended the simulation";
        return BackendStatus::kFailed;
      }
    }
    m.system.realize(m.state(), SimTK::Stage::Acceleration);
    return BackendStatus::kOk;
  } catch (const std::exception& e) {
    m.error = e.what();
  } catch (...) {
    m.error = "unknown exception from Simbody";
  }
  return BackendStatus::kFailed;
}

void SimbodyBackend::read(DofVector& q, DofVector& qd, DofVector& qdd) const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Acceleration);
  q.resize(m.n);
  qd.resize(m.n);
  qdd.resize(m.n);
  for (int k = 0; k < m.n; ++k) {
    const SimTK::MobilizedBody& b = m.mobods[static_cast<std::size_t>(k)];
    q[k] = b.getOneQ(s, 0);
    qd[k] = b.getOneU(s, 0);
    qdd[k] = b.getOneUDot(s, 0);
  }
}

double SimbodyBackend::time_s() const { return impl_->state().getTime(); }

void SimbodyBackend::gravity_torque(DofVector& tau) const {
  Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  m.matter.multiplyBySystemJacobianTranspose(s, m.gravity.getBodyForces(s), m.work_u);
  tau.resize(m.n);
  for (int k = 0; k < m.n; ++k) tau[k] = -m.work_u[m.u_index[static_cast<std::size_t>(k)]];
}

void SimbodyBackend::inverse_dynamics(const DofVector& qdd, DofVector& tau) const {
  Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Velocity);
  for (int k = 0; k < m.n; ++k) m.udot_u[m.u_index[static_cast<std::size_t>(k)]] = qdd[k];
  m.matter.calcResidualForceIgnoringConstraints(s, m.zero_u, m.gravity.getBodyForces(s), m.udot_u,
                                                m.work_u);
  tau.resize(m.n);
  for (int k = 0; k < m.n; ++k) tau[k] = m.work_u[m.u_index[static_cast<std::size_t>(k)]];
}

void SimbodyBackend::multiply_by_inverse_mass(const DofVector& f, DofVector& a) const {
  Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  for (int k = 0; k < m.n; ++k) m.minv_in[m.u_index[static_cast<std::size_t>(k)]] = f[k];
  m.matter.multiplyByMInv(s, m.minv_in, m.minv_out);
  a.resize(m.n);
  for (int k = 0; k < m.n; ++k) a[k] = m.minv_out[m.u_index[static_cast<std::size_t>(k)]];
}

double SimbodyBackend::energy() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Dynamics);
  return m.system.calcEnergy(s);
}

DofVector SimbodyBackend::mass_matrix_diagonal() const {
  const Impl& m = *impl_;
  const SimTK::State& s = m.state();
  m.system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  m.matter.calcM(s, M);
  DofVector d(m.n);
  for (int k = 0; k < m.n; ++k) {
    const int u = m.u_index[static_cast<std::size_t>(k)];
    d[k] = M(u, u);
  }
  return d;
}

const std::string& SimbodyBackend::error() const noexcept { return impl_->error; }

long SimbodyBackend::internal_steps() const { return impl_->integrator->getNumStepsTaken(); }

long SimbodyBackend::realizations() const { return impl_->integrator->getNumRealizations(); }

}  // namespace recede::sim::simbody
