"""Kinematic calibration (issue 18; docs/calibration.md): DH robots, the identification Jacobian
and a Levenberg-Marquardt calibrator that names what the data cannot identify, joint compliance
under gravity identified with the geometry, and the seed's learned residual (ResidualNetwork).

    from flexdyn import calibration as cal
    nominal = cal.DHRobot([(0, 0.135, 0, -np.pi / 2), ...], convention="standard")
    res = cal.calibrate(nominal, q_samples, measured_positions)
    res.robot.pose(q), res.identifiability["unidentifiable"], res.iterations
"""
from .. import _core as _c

DHRobot = _c.DHRobot
DHCompliance = _c.DHCompliance
CalibrationResult = _c.CalibrationResult
to_compliant_model = _c.to_compliant_model
deflected_pose = _c.deflected_pose
deflected_poses = _c.deflected_poses
identification_jacobian = _c.identification_jacobian
calibrate = _c.calibrate
select_poses = _c.select_poses

from .residual_network import ResidualNetwork, TrainingHistory  # noqa: E402

__all__ = ["DHRobot", "DHCompliance", "to_compliant_model", "deflected_pose", "deflected_poses",
           "CalibrationResult", "identification_jacobian", "calibrate", "select_poses", "ResidualNetwork",
           "TrainingHistory"]
