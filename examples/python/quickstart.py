"""flexdyn in a few lines: a rigid arm's dynamics, a compliant arm's static sag, and a simulation.

Run from a clone after `make python`:  python3 examples/python/quickstart.py
"""
import numpy as np

import flexdyn

MODELS = flexdyn.models_dir()

# the rigid tree: one call shape, algorithm(model, data, state..., input)
model = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
data = model.create_data()
q = flexdyn.random_configuration(model, seed=1)
v = np.zeros(model.nv)
tau = flexdyn.rnea(model, data, q, v, np.ones(model.nv))
ddq = flexdyn.aba(model, data, q, v, tau)
print(f"planar 2R: tau = {tau}, aba(rnea(a)) = {ddq} (a = 1)")

# the seed's 6-DOF arm with compliant joints: its static deflection under gravity
cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
rest = flexdyn.static_deflection(cm, np.zeros(6))
err = flexdyn.end_effector_error(cm, rest.q, "tool")
print(f"seed arm at q = 0: tool sags {1e3 * np.linalg.norm(err['position']):.3f} mm ({rest.iterations} Newton iterations)")

# one simulate for every model; here the small-deformation model under the seed's PD law
sm = flexdyn.SmallDeformationModel(cm)
q0 = np.zeros(6)
motion = flexdyn.PointToPointTrajectory(q0, q0 + 0.5, 1.0, "second_degree")
x0 = flexdyn.static_deflection(sm, q0).q
options = flexdyn.SimulationOptions(method="auto", tool_tolerance=1e-6)  # metres at the tool
result = flexdyn.simulate(sm, x0, np.zeros(sm.nx), np.linspace(0.0, 1.0, 11),
                          flexdyn.PDController(sm, motion, gravity_compensation=True), options)
print(f"simulated 1 s in {result.stats.steps} steps of {result.stats.method} "
      f"({1e3 * result.stats.wall_time:.1f} ms); final motor angles {result.q[-1, 0::7]}")
