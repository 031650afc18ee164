"""Old spellings keep working: every module path pyoptc had before its layout by concept
(``pyoptc.batch``, ``pyoptc.crosscheck``'s module, ...) gives the same objects
as the new home, with a DeprecationWarning that names the new path; renamed functions too; every
name ``pyoptc`` offered is still there; ``pyoptc.control`` stays the controllers' public name
without a warning. Oracle: object identity with the new paths, read from the new modules.
"""
from __future__ import annotations

import importlib
import pickle
import subprocess
import sys
import warnings

import pytest

import pyoptc
from pyoptc import _moved

#: what ``import pyoptc`` offered before the layout (its __init__ then), and must still offer
PUBLIC = ["Model", "ModelBuilder", "OperationalSpace", "URDFError", "aba", "aba_derivatives", "center_of_mass",
          "centrifugal_coefficients", "coriolis_coefficients", "coriolis_matrix", "crba", "difference",
          "frame_jacobian", "frame_pose", "gravity", "integrate", "joint_friction_torque", "kinetic_energy",
          "nonlinear_effects", "operational_space", "potential_energy", "rnea", "rnea_derivatives", "DHJoint",
          "model_from_dh", "random_configuration", "SimulationResult", "simulate", "simulate_batch", "control",
          "TorqueDecomposition", "torque_decomposition", "crosscheck", "symbolic", "__version__"]


def public_names(module) -> list[str]:
    names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
    return [n for n in names if not isinstance(getattr(module, n), type(sys))][:5]


def test_every_public_name_is_still_there():
    missing = [n for n in PUBLIC if not hasattr(pyoptc, n)]
    assert not missing
    assert pyoptc.Model.from_dh is pyoptc.model_from_dh
    assert callable(pyoptc.crosscheck)  # the function (its module is pyoptc.analysis.consistency)


@pytest.mark.parametrize("old, new", sorted(_moved.MOVED.items()))
def test_an_old_module_path_gives_the_new_objects_with_a_warning(old, new):
    stand_in = importlib.import_module(old)
    target = importlib.import_module(new)
    names = public_names(target)
    assert names, new
    for name in names:
        with pytest.warns(DeprecationWarning, match=rf"{old}\.{name} is now {new}\.{name}"):
            value = getattr(stand_in, name)
        assert value is getattr(target, name)


@pytest.mark.parametrize("old, new", sorted(_moved.RENAMED.items()))
def test_a_renamed_name_gives_the_new_object_with_a_warning(old, new):
    (module, name), (new_module, new_name) = old, new.split(":")
    with pytest.warns(DeprecationWarning, match=rf"{new_module}\.{new_name}"):
        value = getattr(importlib.import_module(module), name)
    assert value is getattr(importlib.import_module(new_module), new_name)


def test_a_name_the_old_module_did_not_have_is_an_attribute_error_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(AttributeError):
            importlib.import_module("pyoptc.batch").no_such_name


def test_from_import_and_pickles_of_old_paths():
    with pytest.warns(DeprecationWarning):
        from pyoptc.batch import solve_many
    from pyoptc.studies import solve_many as new

    assert solve_many is new
    old_pickle = pickle.dumps(new, protocol=0).replace(b"pyoptc.studies.runner\n", b"pyoptc.batch\n")  # as before
    assert b"pyoptc.batch\n" in old_pickle
    with pytest.warns(DeprecationWarning):
        assert pickle.loads(old_pickle) is new


def test_control_is_public_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        import pyoptc.control
        from pyoptc.control import PD

        assert pyoptc.control is pyoptc.sim.control and PD is pyoptc.sim.control.PD


def test_old_paths_import_nothing_until_used():
    """A stand-in imports its target on first use: ``import pyoptc`` does not load the OCP or casadi."""
    code = ("import sys, pyoptc, pyoptc.batch, pyoptc.study\n"
            "print(sorted(m for m in ('casadi', 'pyoptc.ocp', 'pyoptc.studies') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
