"""LQR gains against python-control's `lqr` on the same A, B (issue 2: max|dK|/max|K| <= 1e-7).

python-control returns K for u = -K x; waverider's K is in the paper's sign, u = u* + K (x - x*),
so K_waverider = -K_control.
"""
import control
import numpy as np
import pytest

Q_RIGID = np.diag([100, 1, 100, 1, 10]) * 1e-4
R = np.diag([1, 1]) * 1e3


def q_flex(q_eta=1e-4):
    return np.diag([100e-4, 1e-4, 100e-4, 1e-4, 10e-4] + [q_eta] * 6)


@pytest.mark.parametrize("design,q", [("rigid", Q_RIGID), ("flexible", q_flex())])
def test_gain_equals_python_control(waverider, design, q):
    out = waverider("lqr", "--design", design)
    a, b, k = np.array(out["A"]), np.array(out["B"]), np.array(out["K"])
    k_ref, _, e_ref = control.lqr(a, b, q, R)
    err = np.max(np.abs(k - (-k_ref))) / np.max(np.abs(k_ref))
    assert err <= 1e-7, err
    # closed-loop eigenvalues agree too
    cl = np.array([complex(e["re"], e["im"]) for e in out["closed_loop"]])
    assert np.allclose(np.sort_complex(cl), np.sort_complex(e_ref), rtol=1e-6, atol=1e-9)
    assert out["riccati_residual"] <= 1e-9


def test_weight_change_follows_python_control(waverider):
    base = waverider("lqr", "--design", "rigid")
    changed = waverider("lqr", "--design", "rigid", "--q-alpha", "10")
    a, b = np.array(changed["A"]), np.array(changed["B"])
    q = Q_RIGID.copy()
    q[1, 1] = 10.0
    k_ref, _, _ = control.lqr(a, b, q, R)
    k0_ref, _, _ = control.lqr(np.array(base["A"]), np.array(base["B"]), Q_RIGID, R)
    k, k0 = np.array(changed["K"]), np.array(base["K"])
    scale = np.max(np.abs(k_ref))
    assert np.max(np.abs(k + k_ref)) / scale <= 1e-7
    # The cheap-control gain is insensitive to q_alpha (x100000 changes K by ~3e-4 of max|K|),
    # but the change is still 3000x the comparison tolerance and equals python-control's.
    dk, dk_ref = k - k0, -(k_ref - k0_ref)
    assert np.max(np.abs(dk)) / scale > 1e-4
    assert np.max(np.abs(dk - dk_ref)) / scale <= 1e-7


Q_INT = [1e-4, 1e-6]  # IntegralWeights::default (src/analysis/lqi.rs)


@pytest.mark.parametrize("design,n", [("rigid", 5), ("flexible", 11)])
def test_lqi_gain_equals_python_control(waverider, design, n):
    """The augmented design (issue 11): python-control's `lqr` on the same augmented (A, B) and
    the Q, R the JSON reports gives the same K to 1e-8 relative. The augmentation itself is
    checked against the plain linearization: A_aug = [[A, 0], [C, 0]] with C selecting v and h."""
    out = waverider("lqr", "--design", design, "--integral")
    plain = waverider("lqr", "--design", design)
    a, b, k = np.array(out["A"]), np.array(out["B"]), np.array(out["K"])
    assert a.shape == (n + 2, n + 2) and b.shape == (n + 2, 2) and k.shape == (2, n + 2)
    assert out["states"][-2:] == ["int_v", "int_h"] and len(out["states"]) == n + 2
    a0 = np.array(plain["A"])
    c = np.zeros((2, n))
    c[0, 0] = c[1, 3] = 1.0
    assert np.array_equal(a[:n, :n], a0) and np.array_equal(a[n:, :n], c) and not a[:, n:].any()
    assert np.array_equal(b[:n], np.array(plain["B"])) and not b[n:].any()
    q, r = np.diag(out["Q"]), np.diag(out["R"])
    assert np.allclose(out["Q"][-2:], Q_INT, rtol=0, atol=0)
    assert np.allclose(out["Q"][:n], np.diag(Q_RIGID if n == 5 else q_flex()), rtol=0, atol=0)
    k_ref, _, e_ref = control.lqr(a, b, q, r)
    err = np.max(np.abs(k - (-k_ref))) / np.max(np.abs(k_ref))
    assert err <= 1e-8, err
    cl = np.array([complex(e["re"], e["im"]) for e in out["closed_loop"]])
    assert np.allclose(np.sort_complex(cl), np.sort_complex(e_ref), rtol=1e-6, atol=1e-9)
    assert out["closed_loop_max_re"] < 0 and out["riccati_residual"] <= 1e-9


def test_lqi_integral_weights_follow_python_control(waverider):
    out = waverider("lqr", "--design", "flexible", "--integral", "--q-int-v", "1e-3", "--q-int-h", "1e-5")
    a, b = np.array(out["A"]), np.array(out["B"])
    assert out["Q"][-2:] == [1e-3, 1e-5]
    k_ref, _, _ = control.lqr(a, b, np.diag(out["Q"]), np.diag(out["R"]))
    assert np.max(np.abs(np.array(out["K"]) + k_ref)) / np.max(np.abs(k_ref)) <= 1e-8
