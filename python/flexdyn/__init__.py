"""flexdyn: dynamics of robots with compliant joints.

The C++ core is the extension module ``flexdyn._core``; this package re-exports
its names. Typical use::

    import flexdyn
    model = flexdyn.load_urdf("robot.urdf")
    data = model.create_data()
    tau = flexdyn.rnea(model, data, q, v, a)
"""
from ._core import (  # noqa: F401
    ArgumentError,
    ConvergenceError,
    CompliantData,
    CompliantJointParams,
    CompliantModel,
    ComputedTorqueController,
    Controller,
    Data,
    Error,
    Model,
    SmallDeformationData,
    SmallDeformationModel,
    ModelError,
    PDController,
    PointToPointTrajectory,
    SimulationError,
    SplineTrajectory,
    Trajectory,
    UrdfError,
    __version__,
    aba,
    aba_batch,
    aba_derivatives,
    compliant_energy,
    compliant_forward_dynamics,
    compliant_forward_dynamics_batch,
    compliant_generalized_forces,
    compliant_inverse_dynamics,
    compute_joint_jacobians,
    crba,
    direction_second_moment,
    dynamic_manipulability,
    end_effector_error,
    forward_kinematics,
    frame_jacobian,
    frame_placement,
    generalized_gravity,
    integrate,
    load_compliant_urdf,
    manipulability,
    manipulability_ellipsoid,
    manipulability_gradient,
    load_compliant_urdf_string,
    load_urdf,
    load_urdf_string,
    neutral,
    nonlinear_effects,
    normalize,
    random_configuration,
    rnea,
    rnea_batch,
    rnea_derivatives,
    sensed_configuration,
    simulate,
    simulate_prescribed,
    simulate_exact,
    small_deformation_forward_dynamics,
    small_deformation_forward_dynamics_batch,
    small_deformation_inverse_dynamics,
    small_static_deflection,
    small_to_exact_state,
    exact_to_small_state,
    static_deflection,
    stochastic_dynamic_manipulability,
    stochastic_manipulability,
    stochastic_singularity_measure,
    task_jacobian,
)
from ._core import (  # noqa: F401  closed chains and parallel-driven mechanisms
    AssemblyResult,
    ClosedLinkBody,
    ClosedLinkController,
    ClosedLinkData,
    ClosedLinkFrame,
    ClosedLinkJoint,
    ClosedLinkModel,
    ClosedLinkPDController,
    ClosedLinkSimulationResult,
    ClosedLinkState,
    ConstrainedDynamics,
    LoopClosureError,
    LoopData,
    ParallelInverseDynamics,
    RigidLoopModel,
    RigidLoopSimulationResult,
    assemble,
    assemble_acceleration,
    assemble_velocity,
    closed_link_dynamics,
    closed_link_energy,
    closed_link_frame_placement,
    closed_link_state_size,
    constrained_forward_dynamics,
    load_closed_link_urdf,
    load_closed_link_urdf_string,
    loop_bias_acceleration,
    loop_energy,
    loop_jacobian,
    loop_residual,
    loop_velocity_map,
    measure_gradient,
    direction_expectation,
    optimize_redundant_configuration,
    pack_closed_link_state,
    parallel_dynamic_manipulability,
    parallel_inverse_dynamics,
    parallel_manipulability_gradient,
    parallel_task_jacobian,
    project_to_constraints,
    simulate_rigid_loop,
    undeformed_closed_link_state,
    unpack_closed_link_state,
)



def models_dir():
    """Directory of the robot models shipped with flexdyn (the seed's arms, a planar 2R arm)."""
    import pathlib

    here = pathlib.Path(__file__).resolve().parent / "models"
    if here.is_dir():
        return here
    return pathlib.Path(__file__).resolve().parents[2] / "models"  # running from a source tree


__all__ = [n for n in dir() if not n.startswith("_")]
