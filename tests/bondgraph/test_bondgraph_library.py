"""Tests of the general bond-graph library against closed-form or hand-derived solutions."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import simpson, solve_ivp

from mtc_mujoco.bondgraph import (
    BondGraph,
    CausalityError,
    Law,
    LinearC,
    LinearI,
    LinearR,
)

M, K, B, F0 = 2.0, 100.0, 0.5, 1.0  # mass-spring-damper parameters (SI)


def _msd_graph() -> BondGraph:
    g = BondGraph("mass_spring_damper")
    se = g.Se("Se_force", effort=lambda t: F0)
    j1 = g.one("J1_v")
    i = g.I("I_mass", law=LinearI(inertia_kg=M))
    c = g.C("C_spring", law=LinearC(compliance_m_per_N=1.0 / K))
    r = g.R("R_damper", law=LinearR(resistance_Ns_per_m=B))
    g.bond(se, j1, name="b_force")
    g.bond(j1, i, name="b_mass")
    g.bond(j1, c, name="b_spring")
    g.bond(j1, r, name="b_damper")
    return g


# --- 1. mass-spring-damper -------------------------------------------------------------------
def test_msd_causality_and_closed_form_response():
    g = _msd_graph()
    report = g.assign_causality()
    assert sorted(report.integral) == ["C_spring", "I_mass"]
    assert report.derivative == [] and report.arbitrary == []
    assert not report.algebraic_loops

    t = np.linspace(0.0, 3.0, 601)
    res = g.simulate(3.0, t_eval=t)
    wn = np.sqrt(K / M)
    zeta = B / (2.0 * np.sqrt(K * M))
    wd = wn * np.sqrt(1.0 - zeta**2)
    x_exact = (F0 / K) * (
        1.0 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    )
    # Tolerance 1e-7 of the peak: the integrator runs at rtol 1e-10 / atol 1e-12, so the
    # global error is orders of magnitude below this; a sign or law error is O(peak).
    peak = np.max(np.abs(x_exact))
    assert_allclose(res.values["q_C_spring"], x_exact, rtol=0.0, atol=1e-7 * peak)
    # the mass velocity is the spring's flow and the damper's flow (common 1-junction flow)
    assert_allclose(res.values["f_R_damper"], res.values["f_I_mass"], rtol=0, atol=1e-15)


def test_msd_energy_balance():
    g = _msd_graph()
    t = np.linspace(0.0, 4.0, 8001)
    res = g.simulate(4.0, t_eval=t)
    v = res.values
    supplied = simpson(v["e_Se_force"] * v["f_Se_force"], x=t)
    dissipated = simpson(v["e_R_damper"] * v["f_R_damper"], x=t)
    stored = 0.5 * K * v["q_C_spring"][-1] ** 2 + v["p_I_mass"][-1] ** 2 / (2.0 * M)
    # Tolerance 1e-8 relative: Simpson's rule on 8001 samples of a smooth response has an
    # error ~h^4 ~ 1e-13; a wrong power sign convention breaks the balance by O(1).
    assert supplied > 0.0
    assert_allclose(stored + dissipated, supplied, rtol=1e-8)


# --- 2. rigidly coupled masses (derivative causality) ------------------------------------------
def test_rigid_masses_on_one_junction_resolve_derivative_causality():
    m1, m2, force = 1.5, 2.5, 3.0
    g = BondGraph("rigid_masses")
    se = g.Se("Se_F", effort=force)
    j = g.one("J1")
    g.bond(se, j)
    g.bond(j, g.I("I_1", law=LinearI(m1)))
    g.bond(j, g.I("I_2", law=LinearI(m2)))
    report = g.assign_causality()
    assert report.derivative == ["I_2"] and report.integral == ["I_1"]
    system = g.compile()
    assert system.state_names == ["p_I_1"]
    x = np.array([0.7])
    accel = system.rhs(0.0, x)[0] / m1
    # 1e-9: the derivative-causality output is found by Newton on central differences of a
    # linear function, exact to rounding (~1e-11); a wrong mass sum is off by >10%.
    assert_allclose(accel, force / (m1 + m2), rtol=1e-9)
    var = system.variables(0.0, x)
    assert_allclose(var["e_I_2"], m2 * force / (m1 + m2), rtol=1e-9)
    assert_allclose(var["p_I_2"], m2 * 0.7 / m1, rtol=1e-12)


def test_masses_joined_by_lever_reflect_inertia():
    m1, m2, n, force = 1.0, 0.5, 3.0, 2.0
    g = BondGraph("lever_masses")
    se = g.Se("Se_F", effort=force)
    ja, jb = g.one("J1_a"), g.one("J1_b")
    tf = g.TF("TF_lever", modulus=n)
    g.bond(se, ja)
    g.bond(ja, g.I("I_1", law=LinearI(m1)))
    g.bond(ja, tf)
    g.bond(tf, jb)
    g.bond(jb, g.I("I_2", law=LinearI(m2)))
    report = g.assign_causality()
    assert report.derivative == ["I_2"]
    res = g.simulate(1.0, t_eval=np.linspace(0.0, 1.0, 11))
    # F = (m1 + n^2 m2) a1 and v2 = n v1; 1e-9 relative (linear, exact up to rounding)
    a1 = force / (m1 + n**2 * m2)
    assert_allclose(res.values["f_I_1"], a1 * res.t, rtol=1e-9, atol=1e-12)
    assert_allclose(res.values["f_I_2"], n * a1 * res.t, rtol=1e-9, atol=1e-12)


# --- 3. springs in series, force source across one of them -----------------------------------
def test_series_springs_with_force_source_derivative_c():
    m, k1, k2, f0, omega_f = 1.0, 200.0, 50.0, 2.0, 3.0
    g = BondGraph("series_springs")
    se = g.Se("Se_F", effort=lambda t: f0 * np.sin(omega_f * t))
    j_a = g.one("J1_node")  # velocity of the massless node between the springs
    j_rel = g.zero("J0_rel")  # force in spring 2, relative velocity v_node - v_mass
    j_m = g.one("J1_mass")
    g.bond(se, j_a)
    g.bond(j_a, g.C("C_1", law=LinearC(1.0 / k1)), name="b_c1")  # spring 1: node to ground
    g.bond(j_a, j_rel)
    g.bond(j_rel, g.C("C_2", law=LinearC(1.0 / k2)))
    g.bond(j_rel, j_m)
    g.bond(j_m, g.I("I_m", law=LinearI(m)))
    report = g.assign_causality(preferred_order=["I_m", "C_1", "C_2"])
    assert report.derivative == ["C_2"]

    # hand derivation: massless node, F + k2 (x_m - x_a) - k1 x_a = 0, m x_m'' = k2 (x_a - x_m)
    # => m x_m'' + ks x_m = a F with ks = k1 k2/(k1+k2), a = k2/(k1+k2); x(0) = v(0) = 0
    ks, a = k1 * k2 / (k1 + k2), k2 / (k1 + k2)
    w = np.sqrt(ks / m)
    t = np.linspace(0.0, 2.0, 201)
    amp = a * f0 / m / (w**2 - omega_f**2)
    v_mass = amp * omega_f * (np.cos(omega_f * t) - np.cos(w * t))
    dF = f0 * omega_f * np.cos(omega_f * t)
    v_node = (dF + k2 * v_mass) / (k1 + k2)
    res = g.simulate(2.0, t_eval=t)
    # 1e-7 of the peak velocity: integrator error ~1e-10, finite-difference dF/dt ~1e-10;
    # dropping dF/dt or a sign changes v_node by O(1).
    scale = np.max(np.abs(v_node))
    assert_allclose(res.values["f_I_m"], v_mass, rtol=0, atol=1e-7 * np.max(np.abs(v_mass)))
    assert_allclose(res.values["f_b_c1"], v_node, rtol=0, atol=1e-7 * scale)


# --- 4. algebraic loop ------------------------------------------------------------------------
def test_resistive_divider_with_inductor_is_algebraic_loop():
    e0, r1, r2, inductance = 2.0, 1.0, 3.0, 0.5
    g = BondGraph("divider")
    se = g.Se("Se_E", effort=e0)
    j1, j0 = g.one("J1_series"), g.zero("J0_node")
    g.bond(se, j1)
    g.bond(j1, g.R("R_1", law=LinearR(r1)))
    g.bond(j1, j0)
    g.bond(j0, g.R("R_2", law=LinearR(r2)))
    g.bond(j0, g.I("I_L", law=LinearI(inductance)))
    report = g.assign_causality()
    assert report.arbitrary == ["R_1"] and report.algebraic_loops
    assert "algebraic loops" in g.state_equations()

    # hand-derived: V = (E - R1 i) R2/(R1+R2), dp/dt = V, i = p/L
    alpha = e0 * r2 / (r1 + r2)
    beta = r1 * r2 / (inductance * (r1 + r2))
    t = np.linspace(0.0, 1.0, 51)
    p_exact = alpha / beta * (1.0 - np.exp(-beta * t))
    res = g.simulate(1.0, t_eval=t)
    # 1e-9 relative to the final value: loop solved by Newton to 1e-12, integrator rtol 1e-10
    assert_allclose(res.values["p_I_L"], p_exact, rtol=0, atol=1e-9 * p_exact[-1])
    v_node = (e0 - r1 * p_exact / inductance) * r2 / (r1 + r2)
    assert_allclose(res.values["e_R_2"], v_node, rtol=0, atol=1e-9 * e0)


# --- 5. transformers ----------------------------------------------------------------------------
def test_tf_reflects_inertia_by_n_squared():
    n, m, force = 6.7, 0.8, 5.0
    g = BondGraph("lever")
    se = g.Se("Se_F", effort=force)
    tf = g.TF("TF_lever", modulus=n)
    j = g.one("J1_load")
    g.bond(se, tf, name="b_in")
    g.bond(tf, j, name="b_out")
    g.bond(j, g.I("I_load", law=LinearI(m)))
    res = g.simulate(1.0, t_eval=np.linspace(0.0, 1.0, 11))
    # input side sees inertia n^2 m: f_in = F t/(n^2 m); e_out = F/n, f_out = n f_in (1e-10)
    assert_allclose(res.values["f_b_in"], force * res.t / (n**2 * m), rtol=1e-10, atol=1e-14)
    assert_allclose(res.values["e_b_out"], force / n, rtol=1e-12)
    assert_allclose(res.values["f_b_out"], n * res.values["f_b_in"], rtol=1e-12)


def test_mtf_with_state_dependent_modulus():
    r_arm, force, inertia = 0.15, 40.0, 0.02
    g = BondGraph("arm")
    j_w = g.one("J1_omega")
    i = g.I("I_arm", law=LinearI(inertia))
    mtf = g.MTF("MTF_arm", modulus=lambda t, s: r_arm * np.cos(s["theta"]))
    j_v = g.one("J1_v")
    se = g.Se("Se_push", effort=force)
    b_arm = g.bond(j_w, i, name="b_arm")
    g.bond(j_w, mtf)
    g.bond(mtf, j_v)
    g.bond(se, j_v)
    g.displacement("theta", bond=b_arm)
    assert g.compile().state_names == ["p_I_arm", "theta"]
    # hand-derived: at J1_v e_b3 = -F, torque e_b2 = n e_b3, at J1_omega e_arm = -e_b2, so
    # J theta'' = +r F cos(theta) (the source delivers power F * r cos(theta) * omega)
    t = np.linspace(0.0, 0.5, 51)
    theta0 = 0.3
    ref = solve_ivp(
        lambda _t, y: [y[1], r_arm * force * np.cos(y[0]) / inertia],
        (0.0, 0.5),
        [theta0, 0.0],
        t_eval=t,
        rtol=1e-12,
        atol=1e-14,
    )
    res = g.simulate(0.5, x0={"theta": theta0}, t_eval=t)
    # 1e-7 absolute on radians: both integrations run at tolerances <= 1e-10
    assert_allclose(res.values["theta"], ref.y[0], rtol=0, atol=1e-7)
    assert_allclose(res.values["f_I_arm"], ref.y[1], rtol=0, atol=1e-6)
    # power conservation of the MTF (exact up to rounding)
    v = res.values
    assert_allclose(v["e_b2"] * v["f_b2"], v["e_b3"] * v["f_b3"], rtol=0, atol=1e-9)


# --- 6. errors ----------------------------------------------------------------------------------
def test_two_effort_sources_on_zero_junction_conflict():
    g = BondGraph("conflict")
    j0 = g.zero("J0_a")
    g.bond(g.Se("Se_1", effort=1.0), j0)
    g.bond(g.Se("Se_2", effort=2.0), j0)
    g.bond(j0, g.C("C_x", law=LinearC(1.0)))
    with pytest.raises(CausalityError, match="J0_a"):
        g.assign_causality()


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda g: g.C("C_bad", law=LinearC(compliance_m_per_N=-1.0)), "C_bad"),
        (lambda g: g.I("I_nan", law=LinearI(inertia_kg=float("nan"))), "I_nan"),
        (lambda g: g.R("R_inf", law=LinearR(resistance_Ns_per_m=np.inf)), "R_inf"),
        (lambda g: g.TF("TF_zero", modulus=0.0), "TF_zero"),
        (lambda g: g.Se("Se_nan", effort=float("nan")), "Se_nan"),
        (lambda g: (g.one("dup"), g.zero("dup")), "duplicate name 'dup'"),
    ],
)
def test_bad_parameters_raise_value_error_naming_element(build, match):
    with pytest.raises(ValueError, match=match):
        build(BondGraph("bad"))


def test_structure_errors():
    g = BondGraph("structure")
    c = g.C("C_1", law=LinearC(1.0))
    j = g.one("J1_x")
    g.bond(c, j)
    with pytest.raises(ValueError, match="C_1"):
        g.bond(j, c)  # a one-port with two bonds
    with pytest.raises(ValueError, match="J1_x"):
        g.assign_causality()  # junction with a single bond
    g2 = BondGraph("tf")
    tf = g2.TF("TF_1", modulus=2.0)
    g2.bond(g2.Se("Se_1", effort=1.0), tf)
    with pytest.raises(ValueError, match="TF_1"):
        g2.assign_causality()  # no bond out


def test_tension_only_spring_law_and_missing_inverse():
    class TensionSpring(Law):
        def __init__(self, k2):
            self.k2 = k2

        def effort(self, q):
            return self.k2 * max(q, 0.0) ** 2

    g = BondGraph("tendon")
    se = g.Se("Se_F", effort=3.0)
    j0 = g.zero("J0")
    g.bond(se, j0)
    g.bond(j0, g.C("C_tendon", law=TensionSpring(10.0)))  # derivative C: needs displacement()
    g.bond(j0, g.I("I_m", law=LinearI(1.0)))
    with pytest.raises(CausalityError, match="C_tendon"):
        g.compile()


# --- 7. text output -----------------------------------------------------------------------------
def test_describe_bonds_and_state_equations_text():
    g = _msd_graph()
    text = g.describe_bonds()
    for name in ("b_force", "b_mass", "b_spring", "b_damper"):
        assert name in text
    assert "b_force: Se_force -> J1_v" in text
    assert "effort imposed by Se_force, flow imposed by J1_v" in text
    assert "effort imposed by C_spring" in text
    eqs = g.state_equations()
    assert "d(p_I_mass)/dt = Se_force(t) - C_spring.effort(q_C_spring) - " in eqs
    assert "R_damper.effort(I_mass.flow(p_I_mass))" in eqs
    assert "d(q_C_spring)/dt = I_mass.flow(p_I_mass)" in eqs
    assert "integral causality" in str(g.causality)


def test_nonlinear_tendon_in_derivative_causality():
    k2 = 4.0e4  # tension-only quadratic spring e = k2 * max(q, 0)^2

    class QuadraticTendon(Law):
        def effort(self, q):
            return k2 * max(q, 0.0) ** 2

        def displacement(self, e):
            return np.sqrt(max(e, 0.0) / k2)

        def energy(self, q):
            return k2 * max(q, 0.0) ** 3 / 3.0

    g = BondGraph("tendon_force_driven")
    se = g.Se("Se_muscle", effort=lambda t: 100.0 + 50.0 * np.sin(3.0 * t))
    j0 = g.zero("J0_tendon")
    g.bond(se, j0)
    g.bond(j0, g.C("C_tendon", law=QuadraticTendon()))
    g.bond(j0, g.I("I_body", law=LinearI(2.0)))
    assert g.assign_causality().derivative == ["C_tendon"]
    t = np.linspace(0.0, 1.0, 21)
    res = g.simulate(1.0, t_eval=t)
    force = 100.0 + 50.0 * np.sin(3.0 * t)
    dforce = 150.0 * np.cos(3.0 * t)
    # q = sqrt(F/k2) => dq/dt = F'/(2 sqrt(k2 F)); 1e-7 relative: central differences of a
    # smooth law with step ~6e-6 are accurate to ~1e-10.
    assert_allclose(res.values["q_C_tendon"], np.sqrt(force / k2), rtol=1e-12)
    assert_allclose(res.values["f_C_tendon"], dforce / (2 * np.sqrt(k2 * force)), rtol=1e-7)


def test_simulation_failure_is_reported():
    g = BondGraph("blows_up")
    se = g.Se("Se_bad", effort=lambda t: np.nan if t > 0.1 else 1.0)
    j = g.one("J1")
    g.bond(se, j)
    g.bond(j, g.I("I_m", law=LinearI(1.0)))
    with pytest.raises(RuntimeError, match="blows_up"):
        g.simulate(1.0)
