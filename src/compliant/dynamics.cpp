// Compliant-joint forward dynamics and energy (see compliant/dynamics.hpp).
#include "flexdyn/compliant/dynamics.hpp"

#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/algorithm/kinematics.hpp"

namespace flexdyn {

CompliantData::CompliantData(const CompliantModel& cm)
    : data(cm.augmented),
      tau(Eigen::VectorXd::Zero(cm.augmented.nv)),
      springs(cm.rigid.njoints),
      u(Eigen::VectorXd::Zero(cm.nu())),
      qdd_given(Eigen::VectorXd::Zero(cm.augmented.nv)),
      prescribed(static_cast<std::size_t>(cm.augmented.njoints), false) {
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const int j = cm.compliant[i] ? cm.rotor_joint[i] : cm.link_joint[i];
    if (j >= 0) prescribed[static_cast<std::size_t>(j)] = true;  // direct/passive joints have no rotor
  }
}

const Eigen::VectorXd& compliant_generalized_forces(const CompliantModel& cm, CompliantData& cd,
                                                    const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                    const Eigen::VectorXd& u) {
  compliant_generalized_forces<double>(cm, cm.augmented, q, v, u, cd.tau, &cd.springs);
  return cd.tau;
}

const Eigen::VectorXd& compliant_forward_dynamics(const CompliantModel& cm, CompliantData& cd,
                                                  const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& u) {
  compliant_generalized_forces(cm, cd, q, v, u);
  return aba(cm.augmented, cd.data, q, v, cd.tau);
}

const Eigen::VectorXd& compliant_inverse_dynamics(const CompliantModel& cm, CompliantData& cd,
                                                  const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                  const Eigen::VectorXd& qdd_motor) {
  detail::check_size<double>(qdd_motor, cm.nu(), "qdd_motor", "compliant_inverse_dynamics");
  cd.u.setZero();
  compliant_generalized_forces(cm, cd, q, v, cd.u);  // springs, dampers, rotor damping; no motors
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    if (cm.compliant[i])
    {
      if (cm.rotor_joint[i] < 0)
        throw ModelError("compliant_inverse_dynamics: joint '" + cm.rigid.names[i] +
                         "' is a direct-drive or passive compliant joint; inverse dynamics handles gear drive and "
                         "rigid joints only (use compliant_forward_dynamics)");
      cd.qdd_given[cm.augmented.joints[cm.rotor_joint[i]].idx_v] = cm.params[i].gear_ratio * qdd_motor[jr.idx_v];
    }
    else
      cd.qdd_given.segment(cm.augmented.joints[cm.link_joint[i]].idx_v, jr.nv()) = qdd_motor.segment(jr.idx_v, jr.nv());
  }
  hybrid_dynamics(cm.augmented, cd.data, q, v, cd.tau, cd.qdd_given, cd.prescribed);
  for (int i = 1; i < cm.rigid.njoints; ++i) {  // what the motors must add to what the springs give
    const auto& jr = cm.rigid.joints[i];
    if (cm.compliant[i]) {
      const int iv = cm.augmented.joints[cm.rotor_joint[i]].idx_v;
      cd.u[jr.idx_v] = cd.data.tau[iv] - cd.tau[iv];
    } else {
      const int iv = cm.augmented.joints[cm.link_joint[i]].idx_v;
      cd.u.segment(jr.idx_v, jr.nv()) = cd.data.tau.segment(iv, jr.nv());
    }
  }
  return cd.u;
}

CompliantEnergy compliant_energy(const CompliantModel& cm, CompliantData& cd, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& v, const Eigen::VectorXd& u) {
  compliant_generalized_forces(cm, cd, q, v, u);
  const Model& m = cm.augmented;
  forward_kinematics(m, cd.data, q, v);
  CompliantEnergy e;
  for (int i = 1; i < m.njoints; ++i) {
    const Inertia& I = m.inertias[i];
    e.kinetic += 0.5 * cd.data.v[i].dot(I * cd.data.v[i]);
    const Eigen::Vector3d c = cd.data.oMi[i].R * I.com + cd.data.oMi[i].p;
    e.gravity -= I.mass * m.gravity.head<3>().dot(c);
  }
  for (int i = 1; i < cm.rigid.njoints; ++i) {
    const auto& jr = cm.rigid.joints[i];
    if (!cm.compliant[i]) {
      const auto& jl = m.joints[cm.link_joint[i]];
      e.motor_power += u.segment(jr.idx_v, jr.nv()).dot(v.segment(jl.idx_v, jr.nv()));
      continue;
    }
    e.elastic += cd.springs[i].potential;
    e.friction += cd.springs[i].friction;
    e.dissipation += cd.springs[i].friction;
    if (cm.rotor_joint[i] < 0) {  // the motor torque acts about the axis between the two links
      e.dissipation += cd.springs[i].dissipation;
      if (cm.params[i].drive == DriveType::Direct) {
        const auto& jl = m.joints[cm.link_joint[i]];
        const SE3 X = joint_transform(jl, SE3(), q);
        e.motor_power += u[jr.idx_v] * jr.axis.dot(X.R * v.segment<3>(jl.idx_v + 3));
      }
      continue;
    }
    const double theta_dot = v[m.joints[cm.rotor_joint[i]].idx_v];
    e.dissipation += cd.springs[i].dissipation + cm.params[i].rotor_damping * theta_dot * theta_dot;
    e.motor_power += u[jr.idx_v] * theta_dot;
  }
  e.total = e.kinetic + e.gravity + e.elastic;
  return e;
}

}  // namespace flexdyn
