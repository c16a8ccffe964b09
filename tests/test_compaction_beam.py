"""Beam elements (3.41)–(3.43) and a single bundle pressed at one node (closed forms)."""
import numpy as np
import pytest

from smcflow.compaction import (BeamModel, bundle_stiffness, cantilever_flexibility, cantilever_rotation, compact,
                                element_stiffness, psi, section_properties)
from smcflow.errors import InputError
from smcflow.mesostructure.stack import Stack

E, G = 5.625e12, 1e9
MODELS = [BeamModel("shear", G), BeamModel("bending", G, E), BeamModel("timoshenko", G, E)]


def rig(model, w=1e-3, e=1e-4, section="rectangle"):
    m = BeamModel(model.kind, model.shear_modulus, model.young_modulus, section)
    gs, ei = m.rigidities(w, e)
    return m, gs[0], ei[0]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_element_symmetric_with_rigid_modes(model):
    m, gs, ei = rig(model)
    le = np.array([1e-3, 5e-3, 2e-2])
    k = element_stiffness(m, le, gs, ei)
    assert np.allclose(k, np.transpose(k, (0, 2, 1)), rtol=0, atol=1e-12 * np.abs(k).max())
    for e, l in enumerate(le):
        if m.kind == "shear":
            modes = [np.ones(2)]
        else:
            modes = [np.array([1, 0, 1, 0.0]), np.array([0, 1, l, 1.0])]  # V = a + b s, θ = b
        for r in modes:
            assert np.abs(k[e] @ r).max() <= 1e-12 * np.abs(k[e]).max() * max(1, l)
        w = np.linalg.eigvalsh(k[e])
        assert np.sum(w > 1e-9 * w.max()) == k.shape[1] - len(modes)  # only the rigid modes are free


def test_timoshenko_limits():
    """Eq. (3.41) tends to (3.42) for Ψ → 0; Ψ(l)² = 12EI/(GSl²) (3.29) for a rectangle."""
    gs, ei = 100.0, 1e-3
    le = np.array([0.01])
    kt = element_stiffness(BeamModel("timoshenko", G, E), le, gs * 1e9, ei)
    kb = element_stiffness(BeamModel("bending", G, E), le, gs, ei)
    assert np.allclose(kt, kb, rtol=1e-7, atol=1e-7 * np.abs(kb).max())
    s_, i_ = section_properties(1e-3, 1e-4)
    assert psi(0.025, 1e-4, E, G) ** 2 == pytest.approx(12 * E * i_ / (G * s_ * 0.025 ** 2), rel=1e-12)
    assert psi(0.025, 1e-4, E, G) == pytest.approx(0.3, rel=1e-12)
    s2, i2 = section_properties(1e-3, 1e-4, "ellipse")
    assert s2 == pytest.approx(np.pi * 1e-7 / 4) and i2 == pytest.approx(np.pi * 1e-3 * 1e-12 / 64)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
@pytest.mark.parametrize("section", ["rectangle", "ellipse"])
def test_closed_form_flexibility_is_clamped_inverse(model, section):
    """The solver's closed-form flexibility equals the inverse of the assembled, clamped K (1e-9)."""
    m, gs, ei = rig(model, section=section)
    s = np.sort(np.r_[0.0, np.random.default_rng(1).random(9) * 0.025, 0.025])
    k = bundle_stiffness(m, s, gs, ei)
    d = m.dofs_per_node
    free = np.arange(d, k.shape[0])
    flex = np.linalg.inv(k[np.ix_(free, free)])
    vi = np.arange(1, s.size) * d - d  # V DoFs among the free ones
    ref = flex[np.ix_(vi, vi)]
    mine = cantilever_flexibility(s[1:, None], s[None, 1:], gs, ei)
    # the reference inverts the clamped K, whose condition number is ~(l/l_e)^4 ~ 1e9 for pure
    # bending: the inversion itself is only good to ~1e-7 there
    tol = 1e-6 if m.kind == "bending" else 1e-9
    assert np.allclose(mine, ref, rtol=tol, atol=0)
    if d == 2:
        ti = vi + 1
        rot = cantilever_rotation(s[1:, None], s[None, 1:], ei)
        assert np.allclose(rot, flex[np.ix_(ti, vi)], rtol=tol, atol=tol * np.abs(rot).max())


def three_point_stack(a=0.01, b=0.02, e=1e-4, w=1e-3):
    """Bundle B (layer 1) on supports A1, A2 (layer 0), pressed by C (layer 2) at a from A1.

    B runs along x from x = 0.03; supports at s = 0.005 and 0.005 + a + b, load at s = 0.005 + a.
    """
    xb0 = 0.03
    sa1, sc, sa2 = 0.005, 0.005 + a, 0.005 + a + b
    lb = sa2 + 0.005
    x = np.array([xb0 + sa1, xb0 + sa2, xb0 + lb / 2, xb0 + sc])
    y = np.full(4, 0.05)
    theta = np.array([np.pi / 2, np.pi / 2, 0.0, np.pi / 2])
    length = np.array([0.02, 0.02, lb, 0.02])
    pairs = np.array([[0, 2], [1, 2], [2, 3]])
    absc = np.array([[0.01, sa1], [0.01, sa2], [sc, 0.01]])
    pts = np.array([[xb0 + sa1, 0.05], [xb0 + sa2, 0.05], [xb0 + sc, 0.05]])
    return Stack(x=x, y=y, theta=theta, length=length, width=np.full(4, w), thickness=np.full(4, e), size=0.1,
                 pairs=pairs, points=pts, abscissae=absc, layer=np.array([0, 0, 1, 2]))


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_single_bundle_pressed_at_one_node(model):
    """Three-point bending of one bundle: F/δ = 1/(a²b²/(3EIL) + ab/(GSL)) (exact FE), to 1e-9."""
    a, b = 0.01, 0.02
    stack = three_point_stack(a, b)
    m, gs, ei = rig(model)
    span = a + b
    compliance = a * a * b * b / (3 * ei * span) + a * b / (gs * span)
    h = stack.height
    vol = float(np.sum(stack.length * stack.width * stack.thickness))
    tau = 1e-6
    phi = vol / (stack.size ** 2 * (h - tau))
    res = compact(stack, m, phi)
    st = res.final
    assert st.tau == pytest.approx(tau, rel=1e-12)
    assert st.platen_force == pytest.approx(tau / compliance, rel=1e-9)
    # the loaded node of B went down by the platen travel; supports did not move
    mesh = res.mesh
    nb = mesh.node_bundle
    sB = mesh.node_s[nb == 2]
    vB = st.deflection[nb == 2]
    assert vB[np.argmin(abs(sB - 0.015))] == pytest.approx(-tau, rel=1e-9)
    assert abs(vB[np.argmin(abs(sB - 0.005))]) < 1e-9 * tau


def test_bad_model_inputs():
    with pytest.raises(InputError, match="shear_modulus"):
        BeamModel("shear", -1.0)
    with pytest.raises(InputError, match=r"shear_modulus: expected a number in Pa \(SI: 1 GPa is 1e9\)"):
        BeamModel("shear", "1GPa")
    with pytest.raises(InputError, match="young_modulus"):
        BeamModel("timoshenko", 1e9, -5.0)
    with pytest.raises(InputError, match="young_modulus"):
        BeamModel("bending", 1e9, None)
    with pytest.raises(InputError, match="young_modulus: the shear model has no Young's modulus"):
        BeamModel("shear", 1e9, 1e10)       # kept and ignored before, while the CLI refused --young
    with pytest.raises(InputError, match="model"):
        BeamModel("plate", 1e9)
    with pytest.raises(InputError, match="section"):
        section_properties(1e-3, 1e-4, "hexagon")
    with pytest.raises(InputError, match="le"):
        element_stiffness(BeamModel("shear", 1e9), [0.0, 1.0], 1.0, 1.0)
