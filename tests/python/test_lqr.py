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
