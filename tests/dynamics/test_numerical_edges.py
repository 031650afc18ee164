"""Numerical edge cases of the algorithms: a massless floating root makes the mass matrix singular on
both sides (C++ and CasADi refuse it the same way), the non-singular variants give the mass-matrix
solution, the singularity threshold is relative; huge and tiny masses and lengths against
Pinocchio; the potential energy counts the fixed root link.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.symbolic as ps
from pyoptc.symbolic.aba import SINGULAR_PIVOT_RATIO, check_mass_matrix

from oracles import assert_close, make_pair
from robots import ROBOTS_DIR
from urdfs import link_xml


def floating_root_model(child_joint, root_mass=0.0, second_child=False):
    """A floating base whose root has `root_mass`, with one (or two) children carrying mass."""
    b = pyoptc.ModelBuilder("root", mass=root_mass, inertia=np.eye(3) * root_mass * 0.1)
    b.add_link("arm", parent="root", joint=child_joint, axis=[0, 0, 1], xyz=[0.2, 0, 0], mass=2.0,
               com=[0.3, 0.1, 0], inertia=np.diag([0.01, 0.02, 0.03]))
    if second_child:
        b.add_link("leg", parent="root", joint="revolute", axis=[1, 0, 0], xyz=[0, 0.2, 0], mass=1.0,
                   com=[0, 0.1, -0.3], inertia=np.diag([0.02, 0.01, 0.03]))
    return b.build(floating_base=True)


@pytest.mark.parametrize("child", ["revolute", "prismatic"])
def test_massless_floating_root_is_singular_on_both_sides(child):
    m = floating_root_model(child)
    rng = np.random.default_rng(2)
    q = np.r_[rng.normal(size=3), rng.normal(size=4), 0.4]
    v, tau = rng.normal(size=m.nv), rng.normal(size=m.nv)
    message = "singular mass matrix at joint 'root_joint'"
    with pytest.raises(ValueError, match=message):
        pyoptc.aba(m, q, v, tau)
    with pytest.raises(ValueError, match=message):
        check_mass_matrix(m, q)  # the CasADi recursion on numbers
    with pytest.raises(ValueError, match=message):
        pyoptc.simulate(m, q, dt=1e-3, steps=2)
    report = pyoptc.crosscheck(m, samples=2)
    assert report.passed, str(report)
    assert report["aba"].skipped.startswith("both refuse: " + message)
    assert report["aba (external forces)"].skipped.startswith("both refuse")


def test_nonsingular_variants_give_the_mass_matrix_solution():
    """A massless floating root with two non-parallel children, a tiny root mass, a massless
    intermediate body: finite answers equal to M^-1 (tau - h) in C++ and CasADi."""
    b = pyoptc.ModelBuilder("base")
    b.add_link("ghost", parent="base", joint="revolute", axis=[0, 0, 1], xyz=[0.1, 0, 0])  # massless
    b.add_link("arm", parent="ghost", joint="revolute", axis=[0, 1, 0], xyz=[0.3, 0, 0], mass=1.5,
               com=[0.2, 0, 0], inertia=np.diag([0.01, 0.02, 0.02]))
    models = [floating_root_model("revolute", second_child=True), floating_root_model("revolute", root_mass=1e-6),
              b.build()]
    rng = np.random.default_rng(4)
    for m in models:
        q = np.r_[rng.normal(size=3), rng.normal(size=4), rng.normal(size=m.nq - 7)] if m.floating_base \
            else rng.normal(size=m.nq)
        v, tau = rng.normal(size=m.nv), rng.normal(size=m.nv)
        a = pyoptc.aba(m, q, v, tau)
        M, h = pyoptc.crba(m, q), pyoptc.nonlinear_effects(m, q, v)
        cond = np.linalg.cond(M)
        assert_close(M @ a + h, tau, rtol=1e-15 * cond, what="M a + h = tau")
        check_mass_matrix(m, q)  # no error
        assert_close(ps.aba(m, q, v, tau), a, rtol=1e-15 * cond, what="CasADi aba")


def test_singularity_threshold_is_relative():
    """One relative threshold: a body whose own inertia is below SINGULAR_PIVOT_RATIO of the
    inertia its joint moves (a nearly massless body whose child joint spins about the same
    axis) is singular, however heavy the robot; above it the answer is finite."""
    def model(scale, tiny):
        b = pyoptc.ModelBuilder("base")
        b.add_link("small", parent="base", joint="revolute", axis=[0, 0, 1], xyz=[0.1, 0, 0], mass=tiny * scale,
                   inertia=np.eye(3) * tiny * scale)
        b.add_link("big", parent="small", joint="revolute", axis=[0, 0, 1], xyz=[0, 0, 0.1], mass=scale,
                   com=[0.5, 0, 0], inertia=np.eye(3) * scale)
        return b.build()

    for scale in [1e-6, 1.0, 1e6]:
        with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_small'"):
            pyoptc.aba(model(scale, 0.01 * SINGULAR_PIVOT_RATIO), [0.1, 0.2], [0, 0], [1, 1])
        with pytest.raises(ValueError, match="singular mass matrix at joint 'base_to_small'"):
            check_mass_matrix(model(scale, 0.01 * SINGULAR_PIVOT_RATIO), [0.1, 0.2])
        m = model(scale, 1e-8)  # near-singular: finite
        a = pyoptc.aba(m, [0.1, 0.2], [0, 0], [scale, scale])
        M, g = pyoptc.crba(m, [0.1, 0.2]), pyoptc.gravity(m, [0.1, 0.2])
        assert_close(a, np.linalg.solve(M, [scale - g[0], scale - g[1]]), rtol=1e-6)


@pytest.mark.parametrize("mass, length", [(1e-6, 1e-3), (1e6, 1e3), (1e-9, 1.0), (1e3, 1e-4)])
def test_huge_and_tiny_magnitudes_match_pinocchio(mass, length, tmp_path):
    xml = ['<robot name="r"><link name="base"/>']
    for i in range(1, 4):
        I = mass * length**2
        xml.append(link_xml(f"l{i}", mass, (I, 2 * I, 2.5 * I, 0.1 * I, 0, 0), (length / 2, 0, 0)))
        xml.append(f'<joint name="j{i}" type="revolute"><parent link="{"base" if i == 1 else f"l{i-1}"}"/>'
                   f'<child link="l{i}"/><origin xyz="{length} 0 0" rpy="0.3 0 0"/><axis xyz="0 {i % 2} {1 - i % 2}"/>'
                   '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
    path = tmp_path / "scaled.urdf"
    path.write_text("".join(xml) + "</robot>")
    pair = make_pair(str(path), False, "scaled")
    rng = np.random.default_rng(7)
    q, v, a = pair.random_state(rng)
    qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
    tau_pin = pair.v_from_pin(pin.rnea(pair.pin, pair.data, qp, vp, ap))
    tau = pyoptc.rnea(pair.model, q, v, a)
    assert np.linalg.norm(tau - tau_pin) <= 1e-9 * np.linalg.norm(tau_pin)
    acc = pyoptc.aba(pair.model, q, v, tau)
    assert np.linalg.norm(acc - a) <= 1e-8 * np.linalg.norm(a)


def test_potential_energy_counts_the_fixed_root_link():
    """potential_energy includes the root link's mass (documented); Pinocchio's leaves it out."""
    assert "fixed root link" in pyoptc.potential_energy.__doc__ and "Pinocchio" in pyoptc.potential_energy.__doc__
    path = str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf")
    pair = make_pair(path, False, "ur5")
    m_root, h_root, _ = pair.model.root_inertia
    assert m_root > 0
    rng = np.random.default_rng(8)
    for _ in range(3):
        q = pair.random_q(rng)
        U_pin = pin.computePotentialEnergy(pair.pin, pair.data, pair.q_to_pin(q))
        # the root link is fixed to the world at the identity: its com is h / m in world coordinates
        assert_close(pyoptc.potential_energy(pair.model, q), U_pin - np.dot(pair.model.gravity, h_root))
