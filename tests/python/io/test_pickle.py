"""Models pickle (io/model_archive.hpp): every kind comes back from pickle, copy.deepcopy and a
worker process computing exactly what the original computes, including every robot of
example-robot-data; a damaged pickle is refused with the field named."""
import copy
import pickle
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import flexdyn
from flexdyn.experiments import _common as C
from flexdyn.reference_data import example_robot_data_dir

MODELS = flexdyn.models_dir()


def rnea_at(model, seed=0):
    rng = np.random.default_rng(seed)
    q = flexdyn.random_configuration(model, seed)
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    return flexdyn.rnea(model, model.create_data(), q, v, a)


def small_rates(sm):
    x = sm.undeformed_state(np.linspace(-0.4, 0.6, sm.nu))
    return flexdyn.small_deformation_forward_dynamics(sm, sm.create_data(), x, 0.1 * np.ones(sm.nx), np.ones(sm.nu))


def compliant_rates(cm):
    q = cm.undeformed_configuration(np.linspace(-0.4, 0.6, cm.nu))
    return flexdyn.compliant_forward_dynamics(cm, cm.create_data(), q, 0.1 * np.ones(cm.nv), np.ones(cm.nu))


def both_ways(model):
    """The model through pickle and through copy.deepcopy."""
    return [pickle.loads(pickle.dumps(model)), copy.deepcopy(model)]


def test_rigid_compliant_and_small_models_pickle_exactly():
    cm, sm = C.seed_arm("8.2", backlash=1e-4)
    for back in both_ways(cm.rigid):
        assert repr(back) == repr(cm.rigid) and back.frame_names == cm.rigid.frame_names
        assert np.array_equal(rnea_at(back), rnea_at(cm.rigid))
    for back in both_ways(cm):
        assert back.compliant_joints == cm.compliant_joints
        assert back.params("joint3").backlash == 1e-4
        assert np.array_equal(compliant_rates(back), compliant_rates(cm))
    for back in both_ways(sm):
        assert np.array_equal(small_rates(back), small_rates(sm))


def test_closed_link_rigid_loop_and_dh_models_pickle_exactly():
    g = flexdyn.load_closed_link_urdf(MODELS / "seed_closed_link_3dof.urdf")
    for back in both_ways(g):
        assert back.joint_names == g.joint_names and back.link_names == g.link_names
        assert pickle.dumps(back) == pickle.dumps(g)
    loop = flexdyn.RigidLoopModel(g)
    back = pickle.loads(pickle.dumps(loop))
    assert back.nq == loop.nq and back.nc == loop.nc
    assert np.array_equal(rnea_at(back.tree), rnea_at(loop.tree))
    robot = flexdyn.calibration.DHRobot([[0, 0.135, 0, -np.pi / 2], [-np.pi / 2, 0, 0.135, 0], [0, 0.12, 0, 0]],
                                        fixed_rows=[3])
    back = pickle.loads(pickle.dumps(robot))
    assert back.fixed_rows == robot.fixed_rows
    assert np.array_equal(back.poses(np.zeros((2, robot.n))), robot.poses(np.zeros((2, robot.n))))


def _rnea_in_worker(model):
    return rnea_at(model)


def test_a_model_computes_the_same_in_a_worker_process():
    cm, _ = C.seed_arm("8.2")
    with ProcessPoolExecutor(1) as pool:
        assert np.array_equal(pool.submit(_rnea_in_worker, cm.rigid).result(), rnea_at(cm.rigid))


def test_every_example_robot_data_robot_pickles(robots):
    checked = 0
    for path in sorted(example_robot_data_dir().rglob("*.urdf")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                model = flexdyn.load_urdf(path, floating_base=True)
            except flexdyn.Error:
                continue  # refused files are test_example_robot_data's business
        back = pickle.loads(pickle.dumps(model))
        assert back.warnings == model.warnings and back.frame_names == model.frame_names, path
        assert np.array_equal(rnea_at(back), rnea_at(model)), path
        checked += 1
    assert checked > 30


def test_a_damaged_pickle_is_refused_naming_the_field():
    state = flexdyn.load_urdf(MODELS / "planar_2r.urdf").__getstate__()[0]
    with pytest.raises(flexdyn.ArgumentError, match="Model archive: expected .* truncated"):
        flexdyn.Model.__new__(flexdyn.Model).__setstate__((state[: len(state) // 2],))
    with pytest.raises(flexdyn.ArgumentError, match="holds a 'Model' archive, not a 'CompliantModel'"):
        flexdyn.CompliantModel.__new__(flexdyn.CompliantModel).__setstate__((state,))
    with pytest.raises(flexdyn.ArgumentError, match="not a flexdyn model archive"):
        flexdyn.Model.__new__(flexdyn.Model).__setstate__(("text",))
