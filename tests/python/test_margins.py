"""`waverider margins` against python-control on the same linear models (issue 26).

The models: A, B of `waverider linearize` (the plant about its own trim) and K of `waverider lqr`
(with --integral the LQI's gain on [x; int_v; int_h]); the loop is assembled here in numpy (the
rigid gain padded with zeros on the eta columns, the integrators int' = (v, h)), the sampled
loop's plant discretized by python-control's `c2d(..., "zoh")` (scipy's expm), the integrators by
forward Euler as the tracking loop does. Nothing of waverider's margins code is used.

* Loop-at-a-time margins: `control.stability_margins(L_i, returnall=True)` with L_i the loop
  broken at input i and the other closed; python-control finds the crossings from the transfer
  function's polynomials (exact up to their conditioning), waverider by bisection on a grid
  (exact to rounding): compared to 1e-6 relative (crossover frequencies, margins in dB/deg,
  delay margins = PM / w_gc). For the sampled loop python-control's polynomial method is not
  usable (it warns and falls back; its crossings of these 11- to 13-state discrete transfer
  functions are wrong), so the reference is its FRD method on a 20000-point grid of its own
  frequency response (grid resolution, within 1e-6 here) plus the crossover at pi/h.
* Disk margin: `control.disk_margins` (slycot's AB13MD, the mu upper bound) on a frequency grid,
  refined around its minimum by two finer grids (grid resolution; after refinement 1e-6).
* Delay margins, independently of any frequency response: the continuous loop with a 10th-order
  Pade delay on the broken input(s) is stable at 0.99 x and unstable at 1.01 x the margin; the
  sampled loop with a delay of whole steps (exact: z^-m) is stable with floor(margin / h) steps and
  unstable with one more.
"""
import numpy as np
import pytest

control = pytest.importorskip("control")
pytest.importorskip("slycot")

H = 0.005
TRACKED = [0, 3]


def loop_models(waverider, design, plant, integral):
    lin = waverider("linearize", f"--{plant}")
    a_p, b_p = np.array(lin["A"]), np.array(lin["B"])
    lq = waverider("lqr", "--design", design, *(["--integral"] if integral else []))
    k = np.array(lq["K"])
    n_p, n_int = a_p.shape[0], 2 if integral else 0
    n_d = k.shape[1] - n_int
    n = n_p + n_int
    a = np.zeros((n, n))
    a[:n_p, :n_p] = a_p
    b = np.zeros((n, 2))
    b[:n_p] = b_p
    kk = np.zeros((2, n))
    kk[:, :n_d] = k[:, :n_d]
    kk[:, n_p:] = k[:, n_d:]
    for r, i in enumerate(TRACKED[:n_int]):
        a[n_p + r, i] = 1.0
    # Sampled: plant by ZOH (python-control), integrators by forward Euler on x_k.
    d = control.c2d(control.ss(a_p, b_p, np.eye(n_p), np.zeros((n_p, 2))), H, "zoh")
    ad = np.eye(n)
    ad[:n_p, :n_p] = d.A
    ad[n_p:, :n_p] = H * a[n_p:, :n_p]
    bd = np.zeros((n, 2))
    bd[:n_p] = d.B
    return (a, b, kk, 0), (ad, bd, kk, H)


def siso(model, i):
    a, b, k, dt = model
    j = 1 - i
    return control.ss(a + b[:, [j]] @ k[[j]], b[:, [i]], -k[[i]], 0, dt)


def mimo(model):
    a, b, k, dt = model
    return control.ss(a, b, -k, np.zeros((2, 2)), dt)


def delayed_loop_response(model, i, tau, w):
    """L_i(jw) of the continuous loop with one delay e^{-jw tau} on both inputs, loop i broken and
    the other closed through its delay: -K_i (jw I - A - B_j e^{-jw tau} K_j)^{-1} B_i e^{-jw tau},
    evaluated here by numpy's linear solves (a frequency response: a delay has no state space)."""
    a, b, k, _ = model
    j = 1 - i
    d = np.exp(-1j * w * tau)[:, None, None]
    m = 1j * w[:, None, None] * np.eye(a.shape[0]) - a - d * (b[:, [j]] @ k[[j]])
    x = np.linalg.solve(m, np.broadcast_to(b[:, [i]], (len(w), a.shape[0], 1)))
    return (-(k[[i]] @ x)[:, 0, 0]) * d[:, 0, 0]


def reference_loop(model, i, delay=0.0):
    """Lower/upper gain margins [dB], PM [deg] at the crossover of smallest |PM|, that crossover,
    the delay margin (min over crossovers of (PM mod 360)/w) and the phase crossover of the
    smaller |dB|, from python-control's crossings. With `delay` (continuous loops): python-control's
    FRD method on a 20000-point grid over waverider's 1e-4 .. 1e4 rad/s of
    `delayed_loop_response` (grid resolution)."""
    sys = siso(model, i)
    dt = model[3]
    if delay > 0:
        w = np.logspace(-4, 4, 20000)
        gm, pm, _, wpc, wgc, _ = control.stability_margins(
            control.frd(delayed_loop_response(model, i, delay, w), w), returnall=True)
        gm, pm, wpc, wgc = map(np.atleast_1d, (gm, pm, wpc, wgc))
    elif dt:
        # The sampled loop: python-control's polynomial method fails on these 11- to 13-state
        # discrete transfer functions (it falls back, and its crossings are wrong), so its FRD
        # method on a dense grid of its own frequency response below pi/h (grid resolution), plus
        # the phase crossover at pi/h itself, where L(-1) is real.
        w = np.logspace(-4, np.log10(np.pi / dt), 20000)[:-1]
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.frd(sys, w), returnall=True)
        gm, pm, wpc, wgc = map(np.atleast_1d, (gm, pm, wpc, wgc))
        l_nyq = complex(sys(-1.0))
        if l_nyq.real < 0:
            gm, wpc = np.append(gm, 1 / abs(l_nyq)), np.append(wpc, np.pi / dt)
    else:
        gm, pm, _, wpc, wgc, _ = control.stability_margins(sys, returnall=True)
        gm, pm, wpc, wgc = map(np.atleast_1d, (gm, pm, wpc, wgc))
    keep = np.isfinite(gm) & (wpc > 0)
    gm, wpc = gm[keep], wpc[keep]
    db = 20 * np.log10(gm)
    up = np.where(db > 0, db, np.inf)
    lo = np.where(db < 0, db, -np.inf)
    upper = float(up.min()) if np.isfinite(up.min(initial=np.inf)) else None
    lower = float(lo.max()) if np.isfinite(lo.max(initial=-np.inf)) else None
    cands = [(abs(v), w) for v, w in zip([lower, upper], [wpc[np.argmax(lo)] if lower is not None else None,
                                                          wpc[np.argmin(up)] if upper is not None else None])
             if v is not None]
    wp = min(cands)[1] if cands else None
    pmw = (pm + 180) % 360 - 180
    c = int(np.argmin(np.abs(pmw)))
    delay = float(np.min(np.deg2rad(pmw % 360) / wgc))
    return {"gain_margin_db": [lower, upper], "phase_margin_deg": float(pmw[c]), "gain_crossover_rad_s": float(wgc[c]),
            "delay_margin_s": delay, "phase_crossover_rad_s": wp}


def close(a, b, rtol, what):
    if a is None or b is None:
        assert a is None and b is None, f"{what}: {a} vs {b}"
        return
    assert abs(a - b) <= rtol * max(abs(a), abs(b)), f"{what}: {a} vs {b} (rel {abs(a - b) / max(abs(a), abs(b)):.2e})"


CASES = [("rigid", "rigid", False), ("flexible", "flexible", False), ("flexible", "flexible", True)]


# README.md's figure: `waverider margins --design flexible --plot FILE` (the flexible case below
# writes it once more; test_readme_margins_figure_is_a_fresh_plot compares them).
FIGURE_CASE = ("flexible", "flexible", False)


@pytest.fixture(scope="module")
def cases(waverider, tmp_path_factory):
    out = {}
    plot = tmp_path_factory.mktemp("margins") / "margins-flexible-lqr.png"
    for design, plant, integral in CASES:
        extra = ["--plot", str(plot)] if (design, plant, integral) == FIGURE_CASE else []
        m = waverider("margins", "--design", design, "--plant", plant, *(["--integral"] if integral else []), *extra)
        out[(design, plant, integral)] = (m, loop_models(waverider, design, plant, integral))
    out["plot"] = plot
    return out


def test_readme_margins_figure_is_a_fresh_plot(cases):
    """docs/figures/margins-flexible-lqr.png (README.md's figure) is what `waverider margins
    --design flexible --plot` writes today: byte for byte (measured so), or else pixel for pixel
    (a PNG encoder may change its metadata or compression, not the image)."""
    from conftest import ROOT

    committed = ROOT / "docs" / "figures" / "margins-flexible-lqr.png"
    fresh = cases["plot"].read_bytes()
    if fresh == committed.read_bytes():
        return
    import matplotlib.image as mpimg

    a, b = mpimg.imread(committed), mpimg.imread(cases["plot"])
    assert a.shape == b.shape and np.array_equal(a, b), (
        "docs/figures/margins-flexible-lqr.png is not the current plot: regenerate it with "
        "`waverider margins --design flexible --plot docs/figures/margins-flexible-lqr.png`")


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
@pytest.mark.parametrize("kind", ["continuous", "sampled"])
def test_loop_at_a_time_equals_python_control(cases, case, kind):
    m, models = cases[case]
    model = models[0 if kind == "continuous" else 1]
    got = m[kind]
    assert got["stable"]
    for i, name in enumerate(["phi", "delta_e"]):
        g = got["loops"][i]
        assert g["input"] == name
        ref = reference_loop(model, i)
        for key in ["phase_margin_deg", "gain_crossover_rad_s", "delay_margin_s", "phase_crossover_rad_s"]:
            close(g[key], ref[key], 1e-6, f"{kind} {name} {key}")
        for s in range(2):
            close(g["gain_margin_db"][s], ref["gain_margin_db"][s], 1e-6, f"{kind} {name} gain margin {s}")


def refined_disk(model):
    """python-control's disk margin on a log grid, refined twice around its minimum."""
    a, b, k, dt = model
    top = np.pi / dt if dt else 1e4
    w = np.logspace(-4, np.log10(top), 4000)
    L = mimo(model)
    for _ in range(3):
        dm, _, _ = control.disk_margins(L, w, returnall=True)
        c = int(np.argmin(dm))
        lo, hi = w[max(c - 1, 0)], w[min(c + 1, len(w) - 1)]
        w = np.linspace(lo, hi, 801)
    dm, dgm, dpm = control.disk_margins(L, w, returnall=True)
    c = int(np.argmin(dm))
    return dm[c], dgm[c], dpm[c]


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
@pytest.mark.parametrize("kind", ["continuous", "sampled"])
def test_disk_margin_equals_python_control(cases, case, kind):
    m, models = cases[case]
    disk = m[kind]["disk"]
    alpha, dgm, dpm = refined_disk(models[0 if kind == "continuous" else 1])
    close(disk["alpha_max"], alpha, 1e-6, "alpha_max")
    close(disk["gain_margin_db"][1], dgm, 1e-6, "disk gain margin")
    close(-disk["gain_margin_db"][0], dgm, 1e-6, "disk gain margin (lower, balanced)")
    close(disk["phase_margin_deg"], dpm, 1e-6, "disk phase margin")


def pade_closed_loop_max_re(model, tau, inputs):
    a, b, k, _ = model
    num, den = control.pade(tau, 10)
    blocks = [control.ss(control.tf(num, den)) if i in inputs else control.ss([], [], [], [[1.0]]) for i in range(2)]
    delay = control.append(*blocks)
    L = mimo(model) * delay
    cl = control.feedback(L, np.eye(2))
    return np.max(np.linalg.eigvals(cl.A).real)


def sampled_spectral_radius(model, m, inputs):
    """x_{k+1} = Phi x + Gamma u_applied, u_k = K x_k delayed by m whole steps on `inputs`."""
    a, b, k, _ = model
    n = a.shape[0]
    size = n + 2 * m
    big = np.zeros((size, size))
    big[:n, :n] = a
    for i in range(2):
        if i in inputs and m > 0:
            big[:n, [n + 2 * (m - 1) + i]] += b[:, [i]]
        else:
            big[:n, :n] += b[:, [i]] @ k[[i]]
    if m > 0:
        big[n:n + 2, :n] = k  # the newest command
        for s in range(1, m):
            big[n + 2 * s:n + 2 * s + 2, n + 2 * (s - 1):n + 2 * s] = np.eye(2)
    return np.max(np.abs(np.linalg.eigvals(big)))


@pytest.mark.parametrize("case", CASES, ids=lambda c: "-".join(map(str, c)))
def test_delay_margins_by_closed_loop_eigenvalues(cases, case):
    m, (cont, samp) = cases[case]
    checks = [("both", m["continuous"]["delay_margin_both_s"], m["sampled"]["delay_margin_both_s"], (0, 1)),
              ("delta_e", m["continuous"]["loops"][1]["delay_margin_s"], m["sampled"]["loops"][1]["delay_margin_s"], (1,))]
    for name, tc, ts, inputs in checks:
        assert pade_closed_loop_max_re(cont, 0.99 * tc, inputs) < 0, name
        assert pade_closed_loop_max_re(cont, 1.01 * tc, inputs) > 0, name
        steps = int(np.floor(ts / H))
        assert sampled_spectral_radius(samp, steps, inputs) < 1, (name, steps)
        assert sampled_spectral_radius(samp, steps + 1, inputs) > 1, (name, steps + 1)


def test_rigid_design_on_flexible_plant_is_unstable(waverider):
    """The rigid LQR on the flexible plant (padded gain): no margins, the closed loop's max Re and
    spectral radius as numpy's eigenvalues of the loop assembled here."""
    m = waverider("margins", "--design", "rigid", "--plant", "flexible")
    cont, samp = loop_models(waverider, "rigid", "flexible", False)
    re = np.max(np.linalg.eigvals(cont[0] + cont[1] @ cont[2]).real)
    rho = np.max(np.abs(np.linalg.eigvals(samp[0] + samp[1] @ samp[2])))
    assert re > 0 and rho > 1
    for kind in ["continuous", "sampled"]:
        g = m[kind]
        assert g["stable"] is False and g["loops"] is None and g["disk"] is None and g["delay_margin_both_s"] is None
    close(m["continuous"]["closed_loop_max_re"], re, 1e-8, "max Re")
    close(m["sampled"]["closed_loop_spectral_radius"], rho, 1e-10, "spectral radius")


def test_python_returns_the_cli_json(waverider):
    import waverider as wr

    for kw, args in [({"design": "rigid"}, ["--design", "rigid"]),
                     ({"design": "rigid", "plant": "flexible"}, ["--design", "rigid", "--plant", "flexible"]),
                     ({"controller": "lqi-scheduled", "mach": 7.7, "altitude": 25500.0, "step": 0.01},
                      ["--controller", "lqi-scheduled", "--mach", "7.7", "--altitude", "25500", "--step", "0.01"])]:
        assert wr.margins(**kw) == waverider("margins", *args)


@pytest.mark.parametrize("kw", [{"design": "stiff"}, {"plant": "x"}, {"step": 0.0}, {"step": float("nan")},
                                {"mach": float("nan")}, {"controller": "pid"},
                                {"integral": True, "controller": "lqi-scheduled"},
                                {"design": "flexible", "plant": "rigid"}])
def test_bad_arguments_raise_value_error(kw):
    import waverider as wr

    with pytest.raises(ValueError):
        wr.margins(**kw)


# --- the LPV model (waverider lpv, waverider.lpv) -------------------------------------------------

LPV_GRID = (("--mach", "8:10:0.5"), ("--altitude", "24000:27000:1000"))


@pytest.fixture(scope="module")
def lpv_files(tmp_path_factory):
    import subprocess

    from conftest import ROOT

    out = tmp_path_factory.mktemp("lpv")
    args = [a for pair in LPV_GRID for a in pair]
    r = subprocess.run([str(ROOT / "target" / "release" / "waverider"), "lpv", *args, "--out", str(out)],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    return out


def test_lpv_npz_json_and_dataset_agree(lpv_files):
    import json

    import waverider as wr

    z = np.load(lpv_files / "lpv.npz")
    assert set(z.files) >= {"mach", "altitude", "A", "B", "C", "D", "x_trim", "u_trim", "trimmed", "states", "inputs"}
    ds = wr.lpv(mach=(8, 10, 0.5), altitude=(24000, 27000, 1000))
    # y = C x + D u with C = I, D = 0 (the states), once for the grid, in all three.
    np.testing.assert_array_equal(z["C"], np.eye(11))
    np.testing.assert_array_equal(z["D"], np.zeros((11, 2)))
    assert ds["A"].dims == ("mach", "altitude", "state", "state_in") and ds["B"].dims[-1] == "input"
    assert z["A"].shape == (5, 4, 11, 11) and z["B"].shape == (5, 4, 11, 2) and z["trimmed"].dtype == bool
    assert list(z["states"]) == list(ds["state"].values) == list(wr.STATE_NAMES)
    assert list(z["inputs"]) == ["phi", "delta_e"]
    for name in ["A", "B", "C", "D", "x_trim", "u_trim", "trimmed"]:
        np.testing.assert_array_equal(z[name], ds[name].values, err_msg=name)
    assert ds["C"].dims == ("state", "state_in") and ds["D"].dims == ("state", "input")
    np.testing.assert_array_equal(z["mach"], [8, 8.5, 9, 9.5, 10])
    j = json.loads((lpv_files / "lpv.json").read_text())
    a_json = np.array([[[[np.nan if v is None else v for v in row] for row in p] for p in m] for m in j["A"]])
    np.testing.assert_array_equal(a_json, z["A"])
    np.testing.assert_array_equal(np.array(j["C"]), z["C"])
    np.testing.assert_array_equal(np.array(j["D"]), z["D"])
    # Ma 9 below 25 km, Ma 9.5 below 26 km and Ma 10 below 27 km have no flexible trim (the
    # elevator's shock detaches): marked, NaN, with the cause.
    t = z["trimmed"]
    assert not t[2, 0] and t[2, 1] and not t[3, 1] and t[3, 2] and not t[4, 2] and t[4, 3]
    assert np.isnan(z["A"][~t]).all() and np.isfinite(z["A"][t]).all() and np.isnan(z["x_trim"][~t]).all()
    assert all("shock detaches" in c for c in ds["cause"].values[~t]) and all(c == "" for c in ds["cause"].values[t])


def test_lpv_point_equals_the_single_linearization(waverider, lpv_files):
    """Ma 8 / 26 km of the grid against `waverider linearize` there (the direct trim; the LPV's
    comes by continuation down the column: the same trim, hence the same central differences)."""
    z = np.load(lpv_files / "lpv.npz")
    lin = waverider("linearize", "--mach", "8", "--altitude", "26000")
    np.testing.assert_allclose(z["x_trim"][0, 2], lin["x"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(z["A"][0, 2], lin["A"], rtol=1e-6, atol=1e-9 * np.abs(lin["A"]).max())
    np.testing.assert_allclose(z["B"][0, 2], lin["B"], rtol=1e-6, atol=1e-9 * np.abs(lin["B"]).max())


def test_lpv_exact_equals_central_differences(lpv_files):
    """`exact=True` (the dual-number Jacobian) against the grid's MODEL.md (S-10.2) central
    differences at every trimmed point: the same trims, and A, B within 1e-6 of each row's scale
    (max |[A B]| of the row), the stencil's truncation and round-off error (tests/analysis.rs
    bounds the stencil against Richardson extrapolation by the same 1e-6 and the exact Jacobian by
    1e-9)."""
    import waverider as wr

    z = np.load(lpv_files / "lpv.npz")
    ds = wr.lpv(mach=(8, 10, 0.5), altitude=(24000, 27000, 1000), exact=True)
    assert ds.attrs["method"] == "exact"
    t = z["trimmed"]
    np.testing.assert_array_equal(ds["trimmed"].values, t)
    np.testing.assert_array_equal(ds["x_trim"].values[t], z["x_trim"][t])
    ab_cd = np.concatenate([z["A"][t], z["B"][t]], axis=2)
    ab_ex = np.concatenate([ds["A"].values[t], ds["B"].values[t]], axis=2)
    scale = np.abs(ab_ex).max(axis=2, keepdims=True)
    err = np.max(np.abs(ab_ex - ab_cd) / scale)
    print(f"lpv exact vs central differences: {err:.2e} of the row scale")
    assert 0 < err <= 1e-6, err


def test_lpv_netcdf_and_mat_round_trip(tmp_path):
    import scipy.io
    import xarray as xr

    import waverider as wr

    ds = wr.lpv(mach=(8, 10, 0.5), altitude=(24000, 27000, 1000), model="rigid", exact=True)
    assert ds.sizes["state"] == 5 and ds.attrs["method"] == "exact"
    ds.to_netcdf(tmp_path / "lpv.nc", engine="h5netcdf")
    back = xr.load_dataset(tmp_path / "lpv.nc", engine="h5netcdf")
    assert back.identical(ds)
    wr.robustness.to_mat(ds, str(tmp_path / "lpv.mat"))
    m = scipy.io.loadmat(tmp_path / "lpv.mat")
    assert m["A"].shape == (5, 5, 5, 4) and m["B"].shape == (5, 2, 5, 4) and m["C"].shape == (5, 5, 5, 4)
    for i in range(5):
        for k in range(4):
            np.testing.assert_array_equal(m["A"][:, :, i, k], ds["A"].values[i, k])
            np.testing.assert_array_equal(m["B"][:, :, i, k], ds["B"].values[i, k])
            np.testing.assert_array_equal(m["C"][:, :, i, k], np.eye(5))
            np.testing.assert_array_equal(m["x_trim"][:, i, k], ds["x_trim"].values[i, k])
    np.testing.assert_array_equal(m["mach"].ravel(), ds["mach"].values)
    assert [str(s[0]) for s in m["states"].ravel()] == list(ds["state"].values)


@pytest.mark.parametrize("kw", [{"mach": (8, 7, 0.5)}, {"mach": (0.5, 1, 0.5)}, {"model": "stiff"},
                                {"altitude": (1, 2, 0)}])
def test_lpv_bad_arguments_raise_value_error(kw):
    import waverider as wr

    with pytest.raises(ValueError):
        wr.lpv(**kw)
