// The plant simulated by MuJoCo: the mechanism written as MJCF, compiled from memory (VFS),
// stepped with RK4 and the command held over the period.

#include "pkm/sim/mujoco_plant.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "pkm/kinematics/inverse_kinematics.hpp"

namespace pkm::sim {

using kin::Status;

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// MuJoCo's default handlers write MUJOCO_LOG.TXT into the working directory and exit. A
// warning is counted in mjData::warning either way (step() reads the counters), so the handler
// does nothing: no I/O in the cycle. An error is a bug here (the model is tiny and fixed), so
// it ends the process with MuJoCo's message.
void ignoreWarning(const char* /*msg*/) {}
[[noreturn]] void abortOnError(const char* msg) {
  std::fprintf(stderr, "MuJoCo error: %s\n", msg);
  std::abort();
}

struct Inertial {
  double mass = 0.0, com = 0.0, inertia = 0.0;
};

// A link with an optional point mass at its far end (the end-effector), about their joint
// centre of mass.
Inertial withTipMass(const model::Link& l, double tip_mass) {
  Inertial r{l.mass, l.com, l.inertia};
  const double m = l.mass + tip_mass;
  if (tip_mass <= 0.0 || m <= 0.0) return r;
  r.mass = m;
  r.com = (l.mass * l.com + tip_mass * l.length) / m;
  r.inertia = l.inertia + l.mass * (l.com - r.com) * (l.com - r.com) +
              tip_mass * (l.length - r.com) * (l.length - r.com);
  return r;
}

std::string inertialXml(const Inertial& in) {
  // Planar motion about z: only the z inertia acts; x and y are set equal to it (a valid
  // inertia, never excited: every hinge axis is z).
  return "<inertial pos=\"" + num(in.com) + " 0 0\" mass=\"" + num(in.mass) + "\" diaginertia=\"" +
         num(in.inertia) + " " + num(in.inertia) + " " + num(in.inertia) + "\"/>";
}

}  // namespace

std::string mujocoModelXml(const model::Mechanism& m, const PlantOptions& options) {
  const int n_chains = m.numChains();
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  for (int joint : m.actuated) {
    if (joint >= n_chains) {
      throw std::invalid_argument(
          "the MuJoCo plant supports actuated base joints (theta) only, not " +
          model::jointName(joint, n_chains));
    }
  }
  for (const model::Drive& d : m.drives) {
    if (d.joint >= n_chains && d.rotor_inertia > 0.0) {
      throw std::invalid_argument("the MuJoCo plant cannot place the rotor inertia of " +
                                  model::jointName(d.joint, n_chains) +
                                  " (an absolute elbow angle)");
    }
  }
  const DriveModel drives = DriveModel::fromMechanism(m, g);
  const MujocoOptions& mo = options.mujoco;
  const std::string solref = num(mo.solref_timeconst) + " " + num(mo.solref_dampratio);

  std::ostringstream x;
  x << "<mujoco model=\"pkm\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << num(mo.timestep) << "\" integrator=\"RK4\" gravity=\""
    << num(m.gravity.x()) << " " << num(m.gravity.y()) << " 0\">\n"
    << "    <flag contact=\"disable\" energy=\"enable\"/>\n"
    << "  </option>\n"
    << "  <worldbody>\n";
  for (int i = 0; i < n_chains; ++i) {
    const model::Chain& c = m.chains[static_cast<std::size_t>(i)];
    const std::string id = std::to_string(i + 1);
    // The joint's drive: rotor inertia as armature; friction of an actuated joint as damping
    // and frictionloss (Plant applies friction to the actuated joints only, as here).
    double armature = 0.0, damping = 0.0, frictionloss = 0.0;
    if (const model::Drive* d = m.driveFor(g.theta(i)); d != nullptr) {
      armature = d->rotor_inertia * d->gear_ratio * d->gear_ratio;
    }
    for (int k = 0; k < g.num_actuated; ++k) {
      if (g.actuated[static_cast<std::size_t>(k)] == g.theta(i) && options.friction) {
        damping = drives[k].viscous_friction;
        frictionloss = drives[k].coulomb_friction;
      }
    }
    const double tip_mass = m.end_effector.chain == i ? m.end_effector.mass : 0.0;
    x << "    <body name=\"proximal" << id << "\" pos=\"" << num(c.base.x()) << " "
      << num(c.base.y()) << " 0\">\n"
      << "      <joint name=\"theta" << id << "\" type=\"hinge\" axis=\"0 0 1\" armature=\""
      << num(armature) << "\" damping=\"" << num(damping) << "\" frictionloss=\""
      << num(frictionloss) << "\" solreffriction=\"" << solref << "\"/>\n"
      << "      " << inertialXml(withTipMass(c.proximal, 0.0)) << "\n"
      << "      <body name=\"distal" << id << "\" pos=\"" << num(c.proximal.length) << " 0 0\">\n"
      << "        <joint name=\"elbow" << id << "\" type=\"hinge\" axis=\"0 0 1\"/>\n"
      << "        " << inertialXml(withTipMass(c.distal, tip_mass)) << "\n"
      << "        <site name=\"tip" << id << "\" pos=\"" << num(c.distal.length) << " 0 0\"/>\n"
      << "      </body>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n  <equality>\n";
  for (int i = 1; i < n_chains; ++i) {
    const std::string id = std::to_string(i + 1);
    x << "    <connect name=\"close" << id << "\" body1=\"distal" << id
      << "\" body2=\"distal1\" anchor=\""
      << num(m.chains[static_cast<std::size_t>(i)].distal.length) << " 0 0\" solref=\"" << solref
      << "\"/>\n";
  }
  x << "  </equality>\n  <actuator>\n";
  for (int k = 0; k < g.num_actuated; ++k) {
    const int joint = g.actuated[static_cast<std::size_t>(k)];
    const double limit = drives[k].torque_limit;
    const std::string id = std::to_string(joint + 1);
    x << "    <motor name=\"tau" << id << "\" joint=\"theta" << id << "\" gear=\"1\"";
    if (options.torque_limits && limit > 0.0) {
      x << " ctrllimited=\"true\" ctrlrange=\"" << num(-limit) << " " << num(limit) << "\"";
    }
    x << "/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  return x.str();
}

MujocoPlant::MujocoPlant() = default;

MujocoPlant::~MujocoPlant() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

void MujocoPlant::configure(const model::Mechanism& mechanism, const PlantOptions& options) {
  if (!(options.period > 0.0) || !std::isfinite(options.period)) {
    throw std::invalid_argument("plant period must be positive");
  }
  const MujocoOptions& mo = options.mujoco;
  if (!(mo.timestep > 0.0) || !(mo.timestep <= options.period)) {
    throw std::invalid_argument("the MuJoCo timestep must be positive and at most the period");
  }
  const double ratio = options.period / mo.timestep;
  if (std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    throw std::invalid_argument("the period must be a whole number of MuJoCo timesteps");
  }
  if (!(mo.solref_timeconst >= 2.0 * mo.timestep) || !(mo.solref_dampratio > 0.0)) {
    // Below two steps MuJoCo would silently clamp the time constant (its refsafe flag).
    throw std::invalid_argument(
        "the MuJoCo solref time constant must be at least two timesteps, its damping ratio > 0");
  }
  const std::string xml = mujocoModelXml(mechanism, options);

  mju_user_warning = ignoreWarning;
  mju_user_error = abortOnError;
  // The VFS is large (mjMAXVFS file names): on the heap, configuration time only.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* kName = "pkm-mechanism.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0) {
    throw std::invalid_argument("MuJoCo: cannot create the in-memory model file");
  }
  const int file = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(kName, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr) throw std::invalid_argument(std::string("MuJoCo: ") + error);
  // The compiler takes a connect's point on body2 where body1's anchor is at qpos0 (every link
  // along +x here, the loop open); the closure is tip to tip: chain 1's tip on body2.
  for (int e = 0; e < model->neq; ++e) {
    mjtNum* data = model->eq_data + static_cast<std::ptrdiff_t>(mjNEQDATA) * e;
    data[3] = mechanism.chains.front().distal.length;
    data[4] = 0.0;
    data[5] = 0.0;
  }

  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
  m_ = model;
  d_ = mj_makeData(m_);
  if (d_ == nullptr) throw std::invalid_argument("MuJoCo: cannot allocate mjData");

  geometry_ = kin::Geometry::fromMechanism(mechanism);
  drives_ = DriveModel::fromMechanism(mechanism, geometry_);
  encoders_.configure(drives_, options.encoders);
  options_ = options;
  steps_ = static_cast<int>(std::lround(ratio));
  const int n_chains = geometry_.num_chains;
  prox_qpos_.assign(static_cast<std::size_t>(n_chains), -1);
  dist_qpos_.assign(static_cast<std::size_t>(n_chains), -1);
  tip_site_.assign(static_cast<std::size_t>(n_chains), -1);
  for (int i = 0; i < n_chains; ++i) {
    const std::string id = std::to_string(i + 1);
    const auto ii = static_cast<std::size_t>(i);
    const int jp = mj_name2id(m_, mjOBJ_JOINT, ("theta" + id).c_str());
    const int jd = mj_name2id(m_, mjOBJ_JOINT, ("elbow" + id).c_str());
    tip_site_[ii] = mj_name2id(m_, mjOBJ_SITE, ("tip" + id).c_str());
    if (jp < 0 || jd < 0 || tip_site_[ii] < 0) throw std::logic_error("MuJoCo model names");
    // Hinges: one qpos and one dof each, at the same address.
    prox_qpos_[ii] = m_->jnt_qposadr[jp];
    dist_qpos_[ii] = m_->jnt_qposadr[jd];
  }
  jacp_.assign(static_cast<std::size_t>(3 * m_->nv), 0.0);
  const int n = geometry_.numJoints();
  state_ = PlantState{};
  state_.q.setZero(n);
  state_.qd.setZero(n);
  state_.tau_applied.setZero(geometry_.num_actuated);
  state_.tau_friction.setZero(geometry_.num_actuated);
  qa_.setZero(geometry_.num_actuated);
  reset_done_ = false;
}

void MujocoPlant::writeJoints(const kin::JointVector& q, const kin::JointVector& qd) {
  const kin::Geometry& g = geometry_;
  for (int i = 0; i < g.num_chains; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    d_->qpos[prox_qpos_[ii]] = q(g.theta(i));
    d_->qpos[dist_qpos_[ii]] = q(g.phi(i)) - q(g.theta(i));  // the elbow hinge is relative
    d_->qvel[prox_qpos_[ii]] = qd(g.theta(i));
    d_->qvel[dist_qpos_[ii]] = qd(g.phi(i)) - qd(g.theta(i));
  }
}

void MujocoPlant::readState() {
  // mj_step leaves the derived quantities at its last RK4 stage: recompute at the final state.
  mj_forward(m_, d_);
  const kin::Geometry& g = geometry_;
  PlantState& s = state_;
  for (int i = 0; i < g.num_chains; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    s.q(g.theta(i)) = d_->qpos[prox_qpos_[ii]];
    s.q(g.phi(i)) = d_->qpos[prox_qpos_[ii]] + d_->qpos[dist_qpos_[ii]];
    s.qd(g.theta(i)) = d_->qvel[prox_qpos_[ii]];
    s.qd(g.phi(i)) = d_->qvel[prox_qpos_[ii]] + d_->qvel[dist_qpos_[ii]];
  }
  const mjtNum* tip1 = d_->site_xpos + 3 * tip_site_[0];
  s.X = Eigen::Vector2d(tip1[0], tip1[1]);
  mj_jacSite(m_, d_, jacp_.data(), nullptr, tip_site_[0]);
  const int nv = m_->nv;
  s.X_d.setZero();
  for (int j = 0; j < nv; ++j) {
    s.X_d.x() += jacp_[static_cast<std::size_t>(j)] * d_->qvel[j];
    s.X_d.y() += jacp_[static_cast<std::size_t>(nv + j)] * d_->qvel[j];
  }
  s.closure_error = 0.0;
  for (int i = 1; i < g.num_chains; ++i) {
    const mjtNum* tip = d_->site_xpos + 3 * tip_site_[static_cast<std::size_t>(i)];
    s.closure_error =
        std::max({s.closure_error, std::fabs(tip[0] - tip1[0]), std::fabs(tip[1] - tip1[1])});
  }
  s.branch = kin::branchOf(g, s.q);
  s.potential_energy = d_->energy[0];
  s.kinetic_energy = d_->energy[1];
  // Friction at the actuated joints: damping plus the frictionloss constraint forces.
  for (int k = 0; k < g.num_actuated; ++k) {
    const int dof = prox_qpos_[static_cast<std::size_t>(g.actuated[static_cast<std::size_t>(k)])];
    s.tau_friction(k) = -m_->dof_damping[dof] * d_->qvel[dof];
  }
  for (int r = 0; r < d_->nefc; ++r) {
    if (d_->efc_type[r] != mjCNSTR_FRICTION_DOF) continue;
    for (int k = 0; k < g.num_actuated; ++k) {
      const int dof = prox_qpos_[static_cast<std::size_t>(g.actuated[static_cast<std::size_t>(k)])];
      if (d_->efc_id[r] == dof) s.tau_friction(k) += d_->efc_force[r];
    }
  }
  s.friction_loss = w_fric_;
  for (int k = 0; k < g.num_actuated; ++k) {
    qa_(k) = s.q(g.actuated[static_cast<std::size_t>(k)]);
  }
  encoders_.sample(qa_);
}

Status MujocoPlant::reset(const Eigen::Vector2d& X, const Eigen::Vector2d& X_d) {
  if (m_ == nullptr) return Status::kInvalidInput;
  if (!X.allFinite() || !X_d.allFinite()) return Status::kInvalidInput;
  const kin::Geometry& g = geometry_;
  // The closed configuration from the project's IK, so that the constraints start satisfied.
  kin::JointVector q, qd;
  Status s = kin::inverseKinematics(g, X, g.branch, q);
  if (s != Status::kOk) return s;
  kin::VelocityMap J;
  s = kin::velocityMap(g, q, J);
  if (s != Status::kOk) return s;
  qd.noalias() = J * X_d;
  mj_resetData(m_, d_);
  writeJoints(q, qd);
  state_.t = 0.0;
  state_.cycle = 0;
  state_.tau_applied.setZero(g.num_actuated);
  state_.saturated = false;
  state_.actuator_work = 0.0;
  w_fric_ = 0.0;
  encoders_.reseed();
  readState();
  reset_done_ = true;
  return Status::kOk;
}

Status MujocoPlant::step(const kin::ActuatorVector& tau_cmd) {
  if (!reset_done_) return Status::kInvalidInput;
  const kin::Geometry& g = geometry_;
  if (tau_cmd.size() != g.num_actuated || !tau_cmd.allFinite()) return Status::kInvalidInput;

  const PlantState saved = state_;
  const double w_fric_saved = w_fric_;
  const double time_saved = d_->time;
  // MuJoCo counts what it refuses in mjData::warning: a control beyond mjMAXVAL (it zeroes
  // it), a bad position, velocity or acceleration (it resets mjData), a singular inertia, a
  // full constraint buffer. Zeroed every period so that each failure is seen.
  for (mjWarningStat& w : d_->warning) w.number = 0;

  if (options_.torque_limits) {
    state_.saturated = drives_.clamp(tau_cmd, state_.tau_applied);
  } else {
    state_.tau_applied = tau_cmd;
    state_.saturated = false;
  }
  for (int k = 0; k < g.num_actuated; ++k) d_->ctrl[k] = state_.tau_applied(k);

  const int nv = m_->nv;
  bool ok = true;
  for (int k = 0; k < steps_ && ok; ++k) {
    mj_step(m_, d_);
    // Friction loss power at the end of the step (rectangle rule per MuJoCo step).
    double p = 0.0;
    for (int j = 0; j < nv; ++j) p += m_->dof_damping[j] * d_->qvel[j] * d_->qvel[j];
    for (int r = 0; r < d_->nefc; ++r) {
      if (d_->efc_type[r] == mjCNSTR_FRICTION_DOF) {
        p -= d_->efc_force[r] * d_->qvel[d_->efc_id[r]];
      }
    }
    w_fric_ += p * m_->opt.timestep;
    for (const int w : {mjWARN_INERTIA, mjWARN_CNSTRFULL, mjWARN_BADQPOS, mjWARN_BADQVEL,
                        mjWARN_BADQACC, mjWARN_BADCTRL}) {
      ok = ok && d_->warning[w].number == 0;
    }
  }
  for (int j = 0; j < m_->nv && ok; ++j)
    ok = std::isfinite(d_->qpos[j]) && std::isfinite(d_->qvel[j]);
  if (!ok) {
    // MuJoCo may have reset mjData: put the start of the period back.
    state_ = saved;
    w_fric_ = w_fric_saved;
    writeJoints(saved.q, saved.qd);
    d_->time = time_saved;
    for (int k = 0; k < g.num_actuated; ++k) d_->ctrl[k] = saved.tau_applied(k);
    for (mjWarningStat& w : d_->warning) w.number = 0;
    mj_forward(m_, d_);  // the derived quantities at the restored state
    return Status::kSingular;
  }
  state_.cycle = saved.cycle + 1;
  state_.t = static_cast<double>(state_.cycle) * options_.period;
  readState();
  // Exact under the zero-order hold: tau is constant over the period.
  for (int k = 0; k < g.num_actuated; ++k) {
    const int joint = g.actuated[static_cast<std::size_t>(k)];
    state_.actuator_work += state_.tau_applied(k) * (state_.q(joint) - saved.q(joint));
  }
  return Status::kOk;
}

PlantKind parsePlantKind(const std::string& name) {
  if (name == "model") return PlantKind::kModel;
  if (name == "mujoco") return PlantKind::kMujoco;
  throw std::invalid_argument("unknown plant '" + name + "' (expected model or mujoco)");
}

const char* toString(PlantKind kind) {
  return kind == PlantKind::kMujoco ? "mujoco" : "model";
}

std::unique_ptr<PlantInterface> makePlant(PlantKind kind, const model::Mechanism& mechanism,
                                          const PlantOptions& options) {
  if (kind == PlantKind::kMujoco) {
    auto p = std::make_unique<MujocoPlant>();
    p->configure(mechanism, options);
    return p;
  }
  auto p = std::make_unique<Plant>();
  p->configure(mechanism, options);
  return p;
}

}  // namespace pkm::sim
