"""flexdyn: dynamics of robots with compliant joints.

The C++ core is the extension module ``flexdyn._core``; this package re-exports all of its names
(the folders of the house: docs/index.md). Typical use::

    import flexdyn
    model = flexdyn.load_urdf("robot.urdf")
    data = model.create_data()
    tau = flexdyn.rnea(model, data, q, v, a)

Every formulation has the same call shape, ``algorithm(model, data, state..., input)``, and one
``simulate(model, q0, v0, t, controller, options)``.
"""
from ._core import *  # noqa: F401,F403  (every public name of the core)
from ._core import __version__  # noqa: F401
from . import calibration  # noqa: F401,E402  (flexdyn.calibration: DH robots and the calibrator)


def models_dir():
    """Directory of the robot models shipped with flexdyn (the seed's arms, a planar 2R arm)."""
    import pathlib

    here = pathlib.Path(__file__).resolve().parent / "models"
    if here.is_dir():
        return here
    return pathlib.Path(__file__).resolve().parents[2] / "models"  # running from a source tree


from .sweeps import case_seed, random_design, sweep  # noqa: E402,F401  (flexdyn.sweep: docs/sweeps.md)
