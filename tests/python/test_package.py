"""The Python package `import waverider` (issue 14): the native API against the CLI's JSON bit for
bit and against model-vectors.json, its errors, the python-control round trip, and the examples.

`make venv` installs the package (editable) into .venv; `make test` runs this file."""
import json
import math
import re
import subprocess
import sys

import control
import numpy as np
import pandas as pd
import pytest

import waverider
import waverider.fmu
from conftest import ROOT

EXE = ROOT / "target" / "release" / "waverider"
VECTORS = json.loads((ROOT / "tests" / "data" / "model-vectors.json").read_text())
NO_TRIM = {"x_cg": -16.109, "m": 2011.0, "I_yy": 486297.0}  # tests/analysis.rs no_flexible_trim_is_reported


def cli(*args):
    """Run the CLI with --json; returns (returncode, parsed JSON or None, stderr)."""
    out = subprocess.run([str(EXE), *args, "--json"], capture_output=True, text=True, cwd=ROOT)
    return out.returncode, (json.loads(out.stdout) if out.returncode == 0 else None), out.stderr.strip()


def cli_ok(*args):
    rc, j, err = cli(*args)
    assert rc == 0, err
    return j


def cli_error(*args):
    """The CLI's one-line message without the 'waverider: error: ' prefix."""
    rc, _, err = cli(*args)
    assert rc == 2 and err.startswith("waverider: error: "), err
    return err[len("waverider: error: "):]


def csv_list(v):
    return ",".join(repr(float(a)) for a in v)


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture(scope="module")
def flex():
    return waverider.Vehicle()


@pytest.fixture(scope="module")
def rigid():
    return waverider.Vehicle(modes=0)


# --- equality with the CLI, bit for bit ----------------------------------------------------------

@pytest.mark.parametrize("name", [tv["name"] for tv in VECTORS["test_vectors"]])
def test_rhs_and_intermediates_equal_cli_eval(name):
    tv = next(t for t in VECTORS["test_vectors"] if t["name"] == name)
    veh = waverider.Vehicle(modes=0 if len(tv["x"]) == 5 else 3)
    j = cli_ok("eval", "--x", csv_list(tv["x"]), "--u", csv_list(tv["u"]))
    assert same_bits(veh.rhs(tv["x"], tv["u"]), j["xdot"])
    inter = veh.intermediates(np.array(tv["x"]), np.array(tv["u"]))
    for key, want in j.items():
        if key in ("model", "x", "u"):
            continue
        assert inter[key] == want, key  # floats compare exactly (the CLI prints round-trip digits)
    assert set(inter) == set(j) - {"model", "x", "u"}


@pytest.mark.parametrize("name", [tv["name"] for tv in VECTORS["test_vectors"]])
def test_rhs_and_intermediates_match_model_vectors(name):
    """The check values of MODEL.md §12 at the tolerances of tests/model_vectors.rs."""
    tv = next(t for t in VECTORS["test_vectors"] if t["name"] == name)
    x = np.array(tv["x"])
    veh = waverider.Vehicle(modes=0 if len(x) == 5 else 3)
    got = veh.rhs(x, tv["u"])
    for i, want in enumerate(tv["rhs"]):
        if "trim_M8" in name:
            tol = 1e-9
            if i >= 6 and i % 2 == 0:
                omega = [22.2, 48.1, 94.8][(i - 6) // 2]
                tol = max(1e-9, 2e-13 * omega ** 2 * abs(x[i - 1]))
        else:
            tol = 1e-9 * max(abs(want), 1e-300)
        assert abs(got[i] - want) <= tol, (i, got[i], want)
    inter = veh.intermediates(x, tv["u"])
    for key, want in tv["intermediates"].items():
        if isinstance(want, bool) or want is None:
            assert inter[key] == want, key
        elif isinstance(want, list):
            assert np.all(np.abs(np.array(inter[key]) - want) <= 1e-9 * np.abs(want)), key
        else:
            assert abs(inter[key] - want) <= 1e-9 * max(abs(want), 1e-9), key


def test_outputs_are_the_intermediates(flex):
    t = flex.trim()
    o, i = flex.outputs(t.x, t.u), flex.intermediates(t.x, t.u)
    assert (o["mach"], o["thrust"], o["lift"], o["drag"], o["pitching_moment"], o["gamma"], o["choked"]) == (
        i["M_inf"], i["Thrust"], i["L"], i["D"], i["M_aero"], i["gamma"], i["choked"])


@pytest.mark.parametrize("model", ["rigid", "flexible"])
def test_trim_linearize_modes_equal_cli(model):
    veh = waverider.Vehicle(modes=0 if model == "rigid" else 3)
    flag = "--" + model
    t = veh.trim(8.0, 26000.0)
    j = cli_ok("trim", flag)
    assert same_bits(t.x, j["x"]) and same_bits(t.u, j["u"]) and same_bits(t.residual, j["residual"])
    assert t.residual_max == j["residual_max"]
    for exact in (False, True):
        a, b = veh.linearize(t.x, t.u, exact=exact)
        jl = cli_ok("linearize", flag, *(["--exact"] if exact else []))
        assert same_bits(a, jl["A"]) and same_bits(b, jl["B"]), exact
    df = veh.modes(8.0, 26000.0)
    jm = cli_ok("modes", flag)["modes"]
    assert list(df.columns) == ["mode", "re", "im", "damping", "frequency"]
    assert df.to_dict("records") == jm


@pytest.mark.parametrize("model", ["rigid", "flexible"])
def test_trim_linearization_lqr_match_model_vectors(model):
    """MODEL.md §12 Ma 8 / 26 km: trim, A, B and K (the tolerances of tests/analysis.rs and cli.rs)."""
    ref = VECTORS["Ma8_26km"]["rigid" if model == "rigid" else "flex"]
    veh = waverider.Vehicle(modes=0 if model == "rigid" else 3)
    t = veh.trim(VECTORS["Ma8_26km"]["Ma"], VECTORS["Ma8_26km"]["h"])
    assert np.all(np.abs(t.x - ref["trim"]["x"]) <= 1e-9 * np.maximum(np.abs(ref["trim"]["x"]), 1.0))
    assert np.all(np.abs(t.u - ref["trim"]["u"]) <= 1e-9)
    a, b = veh.linearize(t.x, t.u)
    for got, want in ((a, np.array(ref["A"])), (b, np.array(ref["B"]))):
        scale = np.max(np.abs(want), axis=0)
        assert np.all(np.abs(got - want) <= 1e-6 * np.abs(want) + 1e-9 * scale)
    k = veh.lqr().K
    assert np.max(np.abs(k - ref["K"])) <= 1e-6 * np.max(np.abs(ref["K"]))
    assert np.max(veh.lqr().E.real) == pytest.approx(ref["closed_loop_max_re"], rel=1e-6)


@pytest.mark.parametrize("design", ["rigid", "flexible"])
def test_lqr_equals_cli_and_python_control(design):
    veh = waverider.Vehicle(modes=0 if design == "rigid" else 3)
    w = {"q_alpha": 10.0}
    lq = veh.lqr(8.0, 26000.0, weights=w)
    j = cli_ok("lqr", "--design", design, "--q-alpha", "10")
    assert same_bits(lq.K, j["K"]) and same_bits(lq.A, j["A"]) and same_bits(lq.B, j["B"])
    assert same_bits(lq.x_trim, j["x_trim"]) and same_bits(lq.u_trim, j["u_trim"])
    assert lq.riccati_residual == j["riccati_residual"]
    assert same_bits(np.diag(lq.Q), [j["weights"][k] for k in ["q_v", "q_alpha", "q_q", "q_h", "q_theta"]]
                     + [j["weights"]["q_eta"]] * (veh.n_states - 5))
    assert same_bits(lq.E.real, [e["re"] for e in j["closed_loop"]])
    # python-control: u = -K x, so its gain is -K; same closed-loop eigenvalues.
    k_ref, _, e_ref = control.lqr(lq.A, lq.B, lq.Q, lq.R)
    assert np.max(np.abs(lq.K + k_ref)) / np.max(np.abs(k_ref)) <= 1e-7
    assert np.allclose(np.sort_complex(lq.E), np.sort_complex(e_ref), rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("design", ["rigid", "flexible"])
def test_lqr_integral_equals_cli_and_python_control(design):
    """lqr(integral=True) is `waverider lqr --integral --json` bit for bit, and python-control's
    `lqr` on the augmented (A, B) (built here from the plain linearization as in test_lqr.py)
    gives the same K to 1e-8 relative."""
    veh = waverider.Vehicle(modes=0 if design == "rigid" else 3)
    n = veh.n_states
    w = {"q_alpha": 10.0, "q_int_v": 1e-3, "q_int_h": 1e-5}
    lq = veh.lqr(8.0, 26000.0, weights=w, integral=True)
    j = cli_ok("lqr", "--design", design, "--integral", "--q-alpha", "10", "--q-int-v", "1e-3", "--q-int-h", "1e-5")
    assert lq.integral and lq.K.shape == (2, n + 2) and lq.states == j["states"]
    assert lq.states == list(waverider.STATE_NAMES[:n]) + ["int_v", "int_h"]
    assert same_bits(lq.K, j["K"]) and same_bits(lq.A, j["A"]) and same_bits(lq.B, j["B"])
    assert same_bits(np.diag(lq.Q), j["Q"]) and same_bits(np.diag(lq.R), j["R"])
    assert same_bits(lq.x_trim, j["x_trim"]) and same_bits(lq.u_trim, j["u_trim"])
    assert same_bits(lq.E.real, [e["re"] for e in j["closed_loop"]])
    assert same_bits(lq.E.imag, [e["im"] for e in j["closed_loop"]])
    assert lq.riccati_residual == j["riccati_residual"] and j["integral_weights"] == {"q_int_v": 1e-3, "q_int_h": 1e-5}
    assert np.diag(lq.Q)[-2:].tolist() == [1e-3, 1e-5]
    # The augmented pair from the plain linearization: A_aug = [[A, 0], [C, 0]], B_aug = [B; 0].
    t = veh.trim(8.0, 26000.0)
    a0, b0 = veh.linearize(t.x, t.u)
    a, b = np.zeros((n + 2, n + 2)), np.zeros((n + 2, 2))
    a[:n, :n], b[:n] = a0, b0
    a[n, 0] = a[n + 1, 3] = 1.0
    assert same_bits(lq.A, a) and same_bits(lq.B, b)
    # scipy's CARE solver, as python-control uses without slycot: the 1e-8 was measured against
    # it; slycot (now installed for the disk margins) solves this 13-state LQI to 1.0004e-8.
    k_ref, _, e_ref = control.lqr(a, b, lq.Q, lq.R, method="scipy")
    err = np.max(np.abs(lq.K + k_ref)) / np.max(np.abs(k_ref))
    assert err <= 1e-8, err
    assert np.allclose(np.sort_complex(lq.E), np.sort_complex(e_ref), rtol=1e-6, atol=1e-9)
    assert np.all(lq.E.real < 0)
    # The defaults are the CLI's too; the plain design is unchanged by the flag's existence.
    d = veh.lqr(integral=True)
    assert same_bits(d.K, cli_ok("lqr", "--design", design, "--integral")["K"])
    plain = veh.lqr()
    assert not plain.integral and plain.K.shape == (2, n) and plain.states == list(waverider.STATE_NAMES[:n])


def test_lqr_integral_weight_errors(flex):
    with pytest.raises(ValueError, match="q_int_v.*needs integral=True"):
        flex.lqr(weights={"q_int_v": 1e-3})
    with pytest.raises(ValueError, match="known weights: .*q_int_v, q_int_h"):
        flex.lqr(weights={"q_int_x": 1.0}, integral=True)
    # The run settings' range and message (issue 21), the CLI's without its "--".
    msg = cli_error("lqr", "--integral", "--q-int-h", "0")
    assert msg == "--q-int-h 0: expected a finite number > 0"
    with pytest.raises(ValueError) as e:
        flex.lqr(weights={"q_int_h": 0.0}, integral=True)
    assert str(e.value) == msg.removeprefix("--").replace("q-int-h", "q_int_h")


def test_statespace_round_trip(flex):
    ss = flex.statespace(8.0, 26000.0)
    assert isinstance(ss, control.StateSpace)
    assert ss.state_labels == list(waverider.STATE_NAMES) and ss.input_labels == ["phi", "delta_e"]
    assert ss.output_labels == list(waverider.STATE_NAMES)
    t = flex.trim()
    a, b = flex.linearize(t.x, t.u)
    assert same_bits(ss.A, a) and same_bits(ss.B, b)
    assert same_bits(ss.C, np.eye(11)) and not ss.D.any()
    lq = flex.lqr()
    k_ref, _, _ = control.lqr(ss, lq.Q, lq.R)
    assert np.max(np.abs(lq.K + k_ref)) / np.max(np.abs(k_ref)) <= 1e-7
    # The closed loop u = -k_ref x is stable in python-control's own terms.
    assert np.all(control.poles(control.ss(ss.A - ss.B @ k_ref, ss.B, ss.C, ss.D)).real < 0)
    rigid = waverider.Vehicle(modes=0).statespace(exact=True)
    assert rigid.nstates == 5 and rigid.state_labels == list(waverider.STATE_NAMES[:5])


@pytest.mark.parametrize("case", [("flexible", "flexible", "gauss-seidel"), ("flexible", "rigid", "gauss-seidel"),
                                  ("rigid", "rigid", "jacobi"), ("rigid", "none", "gauss-seidel")])
def test_simulate_equals_cli_csv_and_json(tmp_path, case):
    plant, controller, ordering = case
    duration = 0.6 if controller == "none" else 12.0
    df, summary = waverider.simulate(plant, controller, ordering=ordering, duration=duration, step=0.005)
    csv = tmp_path / "cli.csv"
    j = cli_ok("simulate", "--plant", plant, "--controller", controller, "--ordering", ordering,
               "--duration", str(duration), "--step", "0.005", "--csv", str(csv))
    ref = pd.read_csv(csv)
    assert list(df.columns) == list(ref.columns) == list(waverider.CSV_COLUMNS)
    assert same_bits(df.to_numpy(), ref.to_numpy())
    assert summary == j
    if (plant, controller) == ("flexible", "rigid"):
        assert summary["verdict"] == "diverged" and abs(summary["diverged_at"] - 0.320) < 1e-9


def test_simulate_with_inputs_table_equals_cli(tmp_path):
    table = np.array([(0.0, 0.29, 0.57), (0.2, 0.31, 0.58), (0.4, 0.30, 0.571), (0.6, 0.29, 0.5738)])
    path = tmp_path / "inputs.csv"
    np.savetxt(path, table, delimiter=",", header="time,phi,delta_e", comments="")
    df, s = waverider.simulate("flexible", "none", inputs=pd.DataFrame(table, columns=["time", "phi", "delta_e"]),
                               duration=0.6, dv0=1.0, dalpha0=0.002, params={"x_cg": -16.7})
    csv = tmp_path / "cli.csv"
    j = cli_ok("simulate", "--plant", "flexible", "--controller", "none", "--inputs", str(path), "--duration", "0.6",
               "--dv0", "1", "--dalpha0", "0.002", "--set", "x_cg=-16.7", "--csv", str(csv))
    assert same_bits(df.to_numpy(), pd.read_csv(csv).to_numpy()) and s == j


# --- batch forms --------------------------------------------------------------------------------

def envelope_csv(tmp_path, *args):
    out = subprocess.run([str(EXE), "envelope", *args, "--out", str(tmp_path)], capture_output=True, text=True,
                         cwd=ROOT)
    assert (tmp_path / "envelope.csv").exists(), out.stderr
    return pd.read_csv(tmp_path / "envelope.csv")  # pandas 3: round-trip float parsing by default


@pytest.mark.parametrize("model,lqr,mach,altitude", [
    ("flexible", True, (7.5, 8.5, 0.5), (24000.0, 28000.0, 2000.0)),
    ("flexible", False, (6.0, 10.0, 2.0), (20000.0, 34000.0, 7000.0)),  # two points without a trim
    ("rigid", True, (6.0, 10.0, 2.0), (20000.0, 34000.0, 7000.0)),
])
def test_envelope_equals_cli_csv(tmp_path, model, lqr, mach, altitude):
    """waverider.envelope is `waverider envelope --out DIR`'s envelope.csv, value for value (the
    floats bit for bit; the CSV's empty cells are NaN/None, its quotes are the CSV's)."""
    df = waverider.envelope(mach, altitude, model=model, lqr=lqr)
    ref = envelope_csv(tmp_path, "--mach", ":".join(map(repr, mach)), "--altitude", ":".join(map(repr, altitude)),
                       f"--{model}", *([] if lqr else ["--no-lqr"]))
    assert list(df.columns) == list(ref.columns) == list(waverider.ENVELOPE_COLUMNS)
    assert len(df) == len(ref) == 9 and df.attrs["model"] == model
    for name in df.columns:
        got, want = df[name], ref[name]
        if name in ("cause", "thrust_margin_status", "method", "note"):
            assert [None if v is None else v.replace('"', "'") for v in got] == \
                [None if isinstance(v, float) and math.isnan(v) else v for v in want], name
        elif name in ("trim", "lqr"):
            assert got.dtype == bool and got.tolist() == want.tolist(), name
        else:
            assert same_bits(got.to_numpy(), want.to_numpy(dtype=float)), name
    assert df["trim"].any() and df["lqr"].any() == lqr
    if model == "flexible" and not lqr:
        assert (~df["trim"]).sum() == 2 and df["cause"].notna().sum() == 2
    # The solver's message, which the CSV does not carry, is there for every point without a trim state.
    assert all(isinstance(d, str) for d, a in zip(df.attrs["detail"], df["alpha"]) if math.isnan(a))


def test_envelope_bad_ranges_have_the_cli_message():
    cases = [({"mach": (8.5, 7.5, 0.5)}, ["--mach", "8.5:7.5:0.5"]),
             ({"altitude": (24000, 28000, 0)}, ["--altitude", "24000:28000:0"]),
             ({"altitude": (24000, float("inf"), 500)}, ["--altitude", "24000:inf:500"]),
             ({"mach": (0.5, 2, 0.5)}, ["--mach", "0.5:2:0.5"])]
    for kwargs, args in cases:
        msg = cli_error("envelope", *args)
        assert msg.startswith("--"), msg
        with pytest.raises(ValueError) as e:
            waverider.envelope(**kwargs)
        assert str(e.value) == msg[2:], (str(e.value), msg)
    with pytest.raises(ValueError, match="mach: expected \\(start, stop, step\\)"):
        waverider.envelope(mach=(7.0, 8.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="model: expected 'rigid' or 'flexible', got 'stiff'"):
        waverider.envelope(mach=(8, 8, 1), altitude=(26000, 26000, 1), model="stiff")


def test_rhs_batch_equals_rhs(flex, rigid):
    rng = np.random.default_rng(3)
    t = flex.trim()
    n = 5000  # 20 blocks of 256 rows, shared between the threads
    X = t.x + rng.normal(0.0, 1.0, (n, 11)) * np.array([10, 1e-3, 1e-3, 10, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2])
    U = t.u + rng.normal(0.0, 1e-3, (n, 2))
    Y = flex.rhs_batch(X, U)
    assert Y.shape == (n, 11) and Y.dtype == np.float64
    for i in [0, 1, 2499, 2500, 4999]:
        assert same_bits(Y[i], flex.rhs(X[i], U[i]))
    assert same_bits(Y, np.array([flex.rhs(x, u) for x, u in zip(X, U)]))
    # Fortran order, lists and the rigid 5-state form.
    assert same_bits(flex.rhs_batch(np.asfortranarray(X[:10]), U[:10].tolist()), Y[:10])
    tr = rigid.trim()
    assert same_bits(rigid.rhs_batch(np.tile(tr.x, (3, 1)), np.tile(tr.u, (3, 1)))[1], rigid.rhs(tr.x, tr.u))
    assert rigid.rhs_batch(np.zeros((0, 5)), np.zeros((0, 2))).shape == (0, 5)


def test_trim_batch_equals_trim(flex):
    machs = [7.5, 8.0, 8.5, 8.0]
    alts = [25000.0, 26000.0, 27000.0, 26000.0]
    df = flex.trim_batch(machs, alts)
    assert list(df["ok"]) == [True, True, True, True]
    for i in range(4):
        t = flex.trim(machs[i], alts[i])
        assert same_bits(df.loc[i, list(waverider.STATE_NAMES)].to_numpy(dtype=float), t.x)
        assert same_bits(df.loc[i, ["phi", "delta_e"]].to_numpy(dtype=float), t.u)
        assert df.loc[i, "residual_max"] == t.residual_max and df.loc[i, "cause"] is None
    assert len(flex.trim_batch(8.0, [25000.0, 26000.0])) == 2  # broadcasting


@pytest.mark.parametrize("mach, altitude", [(float("nan"), 26000.0), (0.5, 26000.0), (8.0, float("inf")),
                                            (8.0, 90000.0), (8.0, -1.0), (8.0, 85999.5)])
def test_trim_batch_refuses_bad_input_as_trim_does(flex, mach, altitude):
    """Bad input is an error naming the row, with the class and the message of trim's own check
    (no "no trim" row); the first bad row is named, however many follow."""
    with pytest.raises(ValueError) as want:
        flex.trim(mach, altitude)
    machs = [8.0, 7.5, mach, 8.0, mach]
    alts = [26000.0, 25000.0, altitude, 26000.0, altitude]
    with pytest.raises(ValueError) as got:
        flex.trim_batch(machs, alts)
    assert type(got.value) is type(want.value)
    assert str(got.value) == f"row 2: {want.value}"


# --- errors ---------------------------------------------------------------------------------------

def test_bad_parameter_has_the_cli_message():
    with pytest.raises(ValueError) as e:
        waverider.Vehicle(m=-1.0)
    assert str(e.value) == cli_error("trim", "--set", "m=-1").removeprefix("--set m=-1: ")
    with pytest.raises(ValueError) as e:
        waverider.Vehicle(x_gc=-16.5)
    assert str(e.value) == cli_error("trim", "--set", "x_gc=-16.5").removeprefix("--set x_gc=-16.5: ")
    with pytest.raises(ValueError, match="parameter modes = 4 is not allowed"):
        waverider.Vehicle(modes=4)
    with pytest.raises(ValueError, match="elastic_coupling"):
        waverider.Vehicle(elastic_coupling="loose")
    with pytest.raises(ValueError, match="x_e"):
        waverider.Vehicle(x_e=-40.0)  # a cross-parameter condition: the elevator off the vehicle
    assert waverider.Vehicle(x_cg=-16.5).params["x_cg"] == -16.5


def test_bad_shapes_name_the_argument(flex, rigid):
    x, u = flex.trim().x, flex.trim().u
    with pytest.raises(ValueError, match=r"^x: expected an array of shape \(11,\), got shape \(5,\)$"):
        flex.rhs(x[:5], u)
    with pytest.raises(ValueError, match=r"^u: expected an array of shape \(2,\), got shape \(3,\)$"):
        flex.rhs(x, [0.2, 0.5, 0.0])
    with pytest.raises(ValueError, match=r"^x: expected an array of shape \(5,\) or \(11,\)"):
        rigid.linearize(np.zeros(7), u)
    with pytest.raises(ValueError, match=r"^x: expected an array of shape \(11,\), got shape \(2, 11\)"):
        flex.outputs(np.zeros((2, 11)), u)
    with pytest.raises(ValueError, match=r"^X: expected an array of shape \(N, 11\), got shape \(4, 5\)$"):
        flex.rhs_batch(np.zeros((4, 5)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"^U: expected an array of shape \(4, 2\)"):
        flex.rhs_batch(np.tile(x, (4, 1)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"^machs: expected an array of shape \(N,\)"):
        flex.trim_batch(np.full((2, 2), 8.0), 26000.0)
    with pytest.raises(ValueError, match=r"^inputs: expected an array of shape \(N, 3\)"):
        waverider.simulate("flexible", "none", inputs=np.zeros((3, 2)))


def test_no_trim_is_a_no_trim_error_with_the_cause():
    veh = waverider.Vehicle(**NO_TRIM)
    with pytest.raises(waverider.NoTrimError) as e:
        veh.trim(8.2147, 22000.0)
    assert isinstance(e.value, ValueError)
    assert "elevator windward shock detaches" in str(e.value)
    assert str(e.value) == cli_error("trim", "--mach", "8.2147", "--altitude", "22000",
                                     *sum((["--set", f"{k}={v:g}"] for k, v in NO_TRIM.items()), []))
    assert waverider.Vehicle(modes=0, **NO_TRIM).trim(8.2147, 22000.0).residual_max <= 1e-10
    with pytest.raises(waverider.NoTrimError):
        veh.lqr(8.2147, 22000.0)
    df = veh.trim_batch(8.2147, [22000.0, 24000.0])
    assert list(df["ok"]) == [False, True] and df.loc[0, "cause"] == str(e.value)  # a valid condition without trim
    assert math.isnan(df.loc[0, "v"]) and df.loc[1, "cause"] is None


def test_outside_the_atmosphere(flex):
    # Bad input, checked by the run settings' validate() (issue 21): a ValueError with the CLI's
    # message without its "--" (before, the trim's ModelError).
    with pytest.raises(ValueError) as e:
        flex.trim(8.0, 90000.0)
    assert type(e.value) is ValueError and e.value.kind == "invalid"
    assert str(e.value) == cli_error("trim", "--altitude", "90000").removeprefix("--")
    x = flex.trim().x.copy()
    x[3] = -10.0
    with pytest.raises(waverider.ModelError, match="outside the US76 atmosphere"):
        flex.rhs(x, [0.2, 0.5])
    X = np.tile(flex.trim().x, (10, 1))
    X[7, 3] = 1e5
    with pytest.raises(waverider.ModelError, match=r"^row 7: altitude 100000 m is outside"):
        flex.rhs_batch(X, np.tile([0.2, 0.5], (10, 1)))
    with pytest.raises(ValueError, match="input v = -1 is not allowed"):
        flex.rhs(np.r_[-1.0, x[1:]], [0.2, 0.5])
    with pytest.raises(ValueError, match="mach"):
        flex.trim(0.5, 26000.0)
    with pytest.raises(ValueError, match=r"^step 0: expected a communication step in \(0, 0.5\] s$"):
        waverider.simulate(step=0.0)
    with pytest.raises(ValueError, match="unknown LQR weight 'q_x'"):
        flex.lqr(weights={"q_x": 1.0})
    with pytest.raises(ValueError, match=r"^r_phi 0: expected a finite number > 0$"):
        flex.lqr(weights={"r_phi": 0.0})
    with pytest.raises(ValueError, match=r"^q_int_v -1: expected a finite number > 0$"):
        flex.lqr(weights={"q_int_v": -1.0}, integral=True)


def test_docstrings_and_names():
    for obj in [waverider.Vehicle, waverider.Vehicle.rhs, waverider.Vehicle.rhs_batch, waverider.Vehicle.trim,
                waverider.Vehicle.trim_batch, waverider.Vehicle.linearize, waverider.Vehicle.lqr,
                waverider.Vehicle.modes, waverider.Vehicle.statespace, waverider.simulate, waverider.envelope]:
        assert obj.__doc__ and ("Parameters" in obj.__doc__ or "Returns" in obj.__doc__), obj
    assert waverider.Vehicle().state_names == list(waverider.STATE_NAMES)
    assert waverider.Vehicle(modes=1).n_states == 7
    assert repr(waverider.Vehicle(modes=0, x_cg=-16.5)) == "Vehicle(modes=0, elastic_coupling='kinematic', x_cg=-16.5)"
    assert issubclass(waverider.NoTrimError, ValueError) and issubclass(waverider.ModelError, ValueError)


# --- the examples ---------------------------------------------------------------------------------

def test_examples_are_typed_and_run(tmp_path):
    """mypy --strict on every script of examples/ (the native API against the .pyi stubs) and on
    the package's fmu and plots modules and its campaign package, then quickstart.py run."""
    typed = sorted((ROOT / "examples").glob("*.py"))
    assert ROOT / "examples" / "quickstart.py" in typed and len(typed) >= 13, typed
    package = [ROOT / "python" / "waverider" / "fmu.py", ROOT / "python" / "waverider" / "plots.py",
               ROOT / "python" / "waverider" / "campaign"]
    out = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", *map(str, typed + package)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "quickstart.py")], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert "short period" in out.stdout and "converged" in out.stdout


def test_closed_loop_example_runs(tmp_path):
    """examples/closed_loop.py through waverider.fmu and waverider.plots (short horizon)."""
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "closed_loop.py"), "--duration", "1",
                          "--out", str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "fig8_flexible_modal_states.png").stat().st_size > 10_000
    assert "flexible plant + LqrRigid" in out.stdout and "diverged" in out.stdout


def test_rhs_and_exact_jacobian_equal_the_model_exchange_fmu(flex):
    """The plant FMU's fmi2GetDerivatives and fmi2GetDirectionalDerivative (dist/HypersonicVehicle.fmu,
    through fmpy) against rhs and linearize(exact=True), bit for bit, at a point off the trim."""
    from ctypes import POINTER, c_double

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model

    path = str(waverider.fmu.DIST / "HypersonicVehicle.fmu")
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="package")
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.enterContinuousTimeMode()
        t = flex.trim()
        x = t.x + np.array([3.0, 0.004, 0.01, 20.0, 0.002, 0.05, 0.1, -0.01, 0.2, 0.003, -0.1])
        u = t.u + np.array([0.01, -0.002])
        fmu.setReal([vr["phi"], vr["delta_e"]], list(u))
        ptr = POINTER(c_double)
        xs = np.ascontiguousarray(x)
        fmu.setContinuousStates(xs.ctypes.data_as(ptr), 11)
        dx = np.zeros(11)
        fmu.getDerivatives(dx.ctypes.data_as(ptr), 11)
        assert same_bits(dx, flex.rhs(x, u))
        ders = [vr[f"der({s})"] for s in waverider.STATE_NAMES]
        seeds = list(waverider.STATE_NAMES) + ["phi", "delta_e"]
        jac = np.array([fmu.getDirectionalDerivative(ders, [vr[s]], [1.0]) for s in seeds]).T
        a, b = flex.linearize(x, u, exact=True)
        assert same_bits(jac[:, :11], a) and same_bits(jac[:, 11:], b)
    finally:
        fmu.terminate()
        fmu.freeInstance()


def test_readme_example_runs():
    """The ten lines of README "Python" run as printed and give the verdict they show; the book's
    copy (docs/python.md) is the same block, so this one run checks both."""
    from docblocks import block
    code = block("README.md", "readme-python")
    assert block("docs/python.md", "python-quickstart") == code
    assert len(code.strip().splitlines()) == 10
    scope = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert (scope["summary"]["verdict"], scope["summary"]["diverged_at"]) == ("diverged", 0.32)


# --- the native verdict and scenario (no CLI needed) against the CLI ------------------------------

def cli_verdict(t, x, x_trim, duration, reference="trim", discard=None):
    """`waverider verdict --json` on the same trajectory (the CLI path, kept only for this comparison)."""
    n = x.shape[1]
    table = np.ascontiguousarray(np.column_stack([t, x]), dtype="<f8")
    args = [str(EXE), "verdict", "--csv", "-", "--format", "f64", "--x-trim",
            ",".join(repr(float(v)) for v in np.asarray(x_trim)[:n]), "--duration", repr(float(duration)),
            "--reference", reference, "--json"]
    if discard is not None:
        args += ["--discard-at", repr(float(discard["time"])), "--discard-reason", discard["message"]]
    out = subprocess.run(args, input=table.tobytes(), capture_output=True)
    assert out.returncode == 0, out.stderr.decode()
    return json.loads(out.stdout)


def verdict_cases():
    """Trajectories with every verdict: the native loops (converged, diverged), a short horizon
    (bounded), a settle-reference drift, and an FMU-style Discard before the threshold."""
    cases = []
    for plant, ctrl in [("flexible", "flexible"), ("flexible", "rigid"), ("rigid", "rigid")]:
        df, _ = waverider.simulate(plant, ctrl)
        n = 5 if plant == "rigid" else 11
        x_trim = waverider.Vehicle(modes=0 if plant == "rigid" else 3).trim().x
        t, x = df["time"].to_numpy(), df[list(waverider.STATE_NAMES[:n])].to_numpy()
        cases.append((f"{plant}/{ctrl}", t, x, x_trim, 30.0, "trim", None))
        cases.append((f"{plant}/{ctrl} settle", t, x, x_trim, 30.0, "settle", None))
        cases.append((f"{plant}/{ctrl} 40 s", t, x, x_trim, 40.0, "trim", None))
        cases.append((f"{plant}/{ctrl} discard", t, x, x_trim, 30.0, "trim",
                      {"time": 0.1, "message": "elevator windward shock detaches"}))
    drift = x.copy()
    drift[:, 0] += 0.1 * t
    cases.append(("drift settle", t, drift, x_trim, 30.0, "settle", None))
    return cases


def test_native_verdict_equals_the_cli():
    seen = set()
    for name, t, x, x_trim, duration, reference, discard in verdict_cases():
        native = waverider.fmu.judge(t, x, x_trim, duration, reference, discard)
        assert native == cli_verdict(t, x, x_trim, duration, reference, discard), name
        seen.add(native["verdict"])
    assert seen == {"converged", "diverged", "bounded"}
    # The nominal scenario and rule, natively and from `waverider scenario --json` (which adds
    # "tracking", the README's listed tracking scenarios as simulate commands, a CLI-only key).
    out = subprocess.run([str(EXE), "scenario", "--json"], capture_output=True, text=True)
    cli = json.loads(out.stdout)
    assert isinstance(cli.pop("tracking"), list)
    assert waverider.fmu.scenario() == cli and "a" in cli["track"]


def test_native_verdict_errors_are_the_clis():
    t = np.arange(0.0, 1.0, 0.005)
    x = np.zeros((len(t), 5))
    with pytest.raises(ValueError) as e:
        waverider._native._judge(t, np.zeros((len(t), 3)), [1.0, 2.0, 3.0], 30.0)
    out = subprocess.run([str(EXE), "verdict", "--csv", "-", "--x-trim", "1,2,3"], input="", capture_output=True,
                         text=True)
    # The CLI's message with the flag spelled as the keyword argument.
    assert out.returncode == 2
    assert str(e.value) == out.stderr.strip().removeprefix("waverider: error: ").replace("--x-trim", "x_trim")
    for kwargs, want in [({"duration": 0.0}, "duration 0: expected a horizon > 0 s"),
                         ({"discard_at": math.nan},
                          "discard_at NaN: expected a time in [0, 0.995] s (the trajectory's first and last times)"),
                         ({"discard_at": 5.0},
                          "discard_at 5: expected a time in [0, 0.995] s (the trajectory's first and last times)"),
                         ({"discard_at": -1.0},
                          "discard_at -1: expected a time in [0, 0.995] s (the trajectory's first and last times)"),
                         ({"reference": "rest"}, "reference: expected 'trim' or 'settle', got 'rest'")]:
        args = {"duration": 30.0, **kwargs}
        with pytest.raises(ValueError, match="^" + re.escape(want) + "$"):
            waverider._native._judge(t, x, np.zeros(5), **args)
    # waverider.fmu.judge restates no check: x's columns and t's length are the native ones'.
    with pytest.raises(ValueError, match=r"^x: expected an array of shape \(N, 5\) or \(N, 11\), got shape \(200, 7\)$"):
        waverider.fmu.judge(t, np.zeros((len(t), 7)), np.zeros(11))
    with pytest.raises(ValueError, match=r"^t: expected 200 times \(one per row of x\), got 199$"):
        waverider.fmu.judge(t[1:], x, np.zeros(5))
    assert waverider.fmu.judge(t, x, np.zeros(11))["rule"] == waverider.fmu.judge(t, x, np.zeros(5))["rule"]
    bad_t = t.copy()
    bad_t[3] = math.inf
    with pytest.raises(ValueError, match=r"^t row 4: time = inf is not allowed: expected a finite time in s$"):
        waverider._native._judge(bad_t, x, np.zeros(5), 30.0)


def test_simulate_errors_by_kind():
    """simulate's errors come from the library's ScenarioError by kind (no text matching): bad values
    are ValueError with the CLI's message (without its --), a missing trim NoTrimError, a point
    outside the model's domain ModelError."""
    for kwargs, flags in [({"step": 0.0}, ["--step", "0"]), ({"duration": -1.0}, ["--duration", "-1"]),
                          ({"tolerance": 1.0}, ["--tolerance", "1"]), ({"dq0": math.inf}, ["--dq0", "inf"]),
                          ({"mach": 0.5}, ["--mach", "0.5"]),
                          ({"first_input": "trim"}, ["--first-input", "trim"])]:
        with pytest.raises(ValueError) as e:
            waverider.simulate(**kwargs)
        assert type(e.value) is ValueError
        cli_msg = cli_error("simulate", *flags)
        if "first" in flags[0]:
            assert cli_msg == "--first-input trim needs --ordering jacobi and a controller"
            assert str(e.value) == "first_input 'trim' needs ordering 'jacobi' and a controller"
        else:
            assert str(e.value) == cli_msg.removeprefix("--"), (kwargs, cli_msg)
        assert e.value.kind == ("first_input_trim_needs_jacobi" if "first" in flags[0] else "invalid")
    with pytest.raises(ValueError, match="^inputs needs controller 'none'$") as e:
        waverider.simulate("flexible", "rigid", inputs=np.zeros((2, 3)))
    assert e.value.kind == "inputs_need_no_controller"
    # Rows count from 1, as the verdict's trajectory rows (t row 4 is t[3]).
    with pytest.raises(ValueError, match=r"^inputs row 2: time 0 is before the previous row's 1; times must not decrease$") as e:
        waverider.simulate("flexible", "none", inputs=[[1.0, 0.3, 0.0], [0.0, 0.3, 0.0]])
    assert e.value.kind == "input_row"
    with pytest.raises(ValueError, match=r"^inputs row 1: phi = -0.1 is not allowed"):
        waverider.simulate("flexible", "none", inputs=[[0.0, -0.1, 0.0]])
    with pytest.raises(waverider.NoTrimError) as e:
        waverider.simulate(params=NO_TRIM, mach=8.2147, altitude=22000.0, controller="none")
    assert str(e.value).startswith("plant: initial trim failed: no trim at Mach 8.2147")
    assert e.value.kind == "start"
    # The tracking path answers a missing trim as the regulator path does (issue 21 review).
    with pytest.raises(waverider.NoTrimError) as e:
        waverider.simulate(params=NO_TRIM, mach=8.2147, altitude=22000.0, controller="lqi-flexible")
    assert str(e.value).startswith("plant: initial trim failed: no trim at Mach 8.2147")
    assert e.value.kind == "start"
    # An altitude outside the atmosphere is bad input, refused by the run settings' validate()
    # before the trim (issue 21; before, the start's ModelError).
    with pytest.raises(ValueError, match=r"^altitude 90000: expected an altitude in \[0, 85999\] m") as e:
        waverider.simulate(altitude=90000.0, controller="none")
    assert type(e.value) is ValueError and e.value.kind == "invalid"
    # A weight is a run setting (issue 21): the CLI's message without its "--".
    with pytest.raises(ValueError, match=r"^r_phi 0: expected a finite number > 0$") as e:
        waverider.simulate(weights={"r_phi": 0.0})
    assert type(e.value) is ValueError
    assert cli_error("simulate", "--r-phi", "0") == "--r-phi 0: expected a finite number > 0"
    with pytest.raises(ValueError, match="^parameter m = -1 is not allowed") as e:
        waverider.simulate(params={"m": -1.0})
    assert type(e.value) is ValueError


@pytest.mark.parametrize("integral", [False, True])
def test_lqr_s_solves_the_care(flex, integral):
    """Lqr.S against scipy's CARE solver (an independent one): every entry agrees relative to
    its row's and column's scale, S solves the CARE (residual computed here in numpy, to the
    library's CARE_TOL = 1e-9), scipy's gain -R^-1 B^T S_ref is the design's K, and K is
    exactly the gain of S (the S behind K)."""
    from scipy.linalg import solve_continuous_are

    d = flex.lqr(integral=integral)
    S = d.S
    A, B, Q, R = d.A, d.B, d.Q, d.R
    ref = solve_continuous_are(A, B, Q, R)
    assert S.shape == (A.shape[0],) * 2
    scale = np.sqrt(np.abs(np.outer(np.diag(ref), np.diag(ref))))
    assert np.all(np.diag(ref) > 0)
    err = np.abs(S - ref) / scale
    assert err.max() <= 1e-8, (err.max(), np.unravel_index(err.argmax(), err.shape))
    atp, pa, pgp = A.T @ S, S @ A, S @ B @ np.linalg.solve(R, B.T) @ S
    rel = np.linalg.norm(atp + pa - pgp + Q) / (np.linalg.norm(atp) + np.linalg.norm(pa) + np.linalg.norm(pgp) + np.linalg.norm(Q))
    assert rel <= 1e-9, rel
    K_ref = -np.linalg.solve(R, B.T @ ref)
    assert np.abs(K_ref - d.K).max() <= 1e-7 * np.abs(d.K).max()
    K = -np.linalg.solve(R, B.T @ S)
    assert np.abs(K - d.K).max() <= 1e-12 * np.abs(d.K).max()


def test_lqr_s_from_many_threads(flex):
    """Threads reading S of one LQI design (solved on first use) all get it, none deadlocks."""
    import threading

    for _ in range(5):
        d = flex.lqr(integral=True)
        out = []
        barrier = threading.Barrier(4)

        def read():
            barrier.wait()
            out.append(d.S)

        threads = [threading.Thread(target=read, daemon=True) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=30)
        assert not any(t.is_alive() for t in threads), "a thread is stuck reading Lqr.S"
        assert len(out) == 4 and all(np.array_equal(o, out[0]) for o in out)


# --- the GIL --------------------------------------------------------------------------------------

def _timed(f):
    """Run f in a thread; returns (thread, record) with record filled with (start, end)."""
    import threading
    import time

    rec = {}

    def body():
        rec["start"] = time.perf_counter()
        f()
        rec["end"] = time.perf_counter()

    th = threading.Thread(target=body)
    th.start()
    return th, rec


@pytest.mark.parametrize("batch", ["trim_batch", "rhs_batch"])
def test_batch_functions_release_the_gil(flex, batch):
    """While a long batch runs in one thread, a pure-Python loop in another keeps running: it
    could not if the batch held the GIL (a native call that keeps it never yields it)."""
    import time

    x, u = flex.trim().x, flex.trim().u
    if batch == "trim_batch":
        machs = np.repeat(np.linspace(7.0, 9.0, 40), 40)
        alts = np.tile(np.linspace(24000.0, 28000.0, 40), 40)

        def work():
            flex.trim_batch(machs, alts)
    else:
        X, U = np.tile(x, (400_000, 1)), np.tile(u, (400_000, 1))

        def work():
            flex.rhs_batch(X, U)
    th, rec = _timed(work)
    beats = []
    while th.is_alive():
        beats.append(time.perf_counter())
    th.join()
    start, end = rec["start"], rec["end"]
    inside = [b for b in beats if start < b < end]
    duration = end - start
    assert duration > 0.05, duration
    gaps = np.diff([start, *inside, end])
    # The loop ran through the batch: thousands of beats, no stall of more than half the batch.
    assert len(inside) > 1000 and gaps.max() < 0.5 * duration, (len(inside), gaps.max(), duration)


def _native_thread_cpu(call):
    """Run call() while a Python thread watches /proc/self/task: the CPU time (ns, schedstat) of
    each thread that appeared during the call, other than the watcher, at its last sighting."""
    import os
    import threading
    import time

    before = set(os.listdir("/proc/self/task"))
    seen: dict[str, int] = {}
    stop = threading.Event()
    me: list[str] = []

    def watch():
        me.append(str(threading.get_native_id()))
        while not stop.is_set():
            for tid in set(os.listdir("/proc/self/task")) - before - set(me):
                try:
                    with open(f"/proc/self/task/{tid}/schedstat") as f:
                        seen[tid] = max(seen.get(tid, 0), int(f.read().split()[0]))
                except (FileNotFoundError, ProcessLookupError):
                    pass  # ended between the listing and the read
            time.sleep(0.001)

    th = threading.Thread(target=watch)
    th.start()
    while not me:
        pass
    try:
        result = call()
    finally:
        stop.set()
        th.join()
    return result, seen


def test_rhs_batch_runs_on_two_threads_with_the_serial_results(flex):
    """One rhs_batch runs its rows on one scoped thread per available core (2 here), each of which
    computes a share of them (its CPU time, /proc/self/task/TID/schedstat, is at least 5 % of the
    threads' total: a thread that got no block has only its start-up), and the result is bit for
    bit the serial one (rhs row by row). The speed-up is a benchmark figure:
    ``python examples/bench_python.py --json-out FILE`` (README, Python)."""
    import os

    cores = len(os.sched_getaffinity(0))
    if cores < 2:
        pytest.skip(f"one core available (affinity {os.sched_getaffinity(0)}): rhs_batch runs on one thread")
    t = flex.trim()
    rng = np.random.default_rng(3)
    scale = np.array([10, 1e-3, 1e-3, 10, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2])
    X = t.x + rng.normal(0.0, 1.0, (200_000, 11)) * scale
    U = t.u + rng.normal(0.0, 1e-3, (200_000, 2))
    Y, cpu = _native_thread_cpu(lambda: flex.rhs_batch(X, U))
    assert len(cpu) == min(cores, -(-len(X) // 256)), cpu  # one per core (256-row blocks: plenty)
    total = sum(cpu.values())
    assert all(ns >= 0.05 * total for ns in cpu.values()), cpu
    assert same_bits(Y, np.array([flex.rhs(x, u) for x, u in zip(X, U)]))


def test_two_trim_batches_run_concurrently(flex):
    """Two threads calling trim_batch overlap in time (with the GIL held they would run one after
    the other)."""
    machs = np.repeat(np.linspace(7.0, 9.0, 30), 30)
    alts = np.tile(np.linspace(24000.0, 28000.0, 30), 30)
    (t1, r1), (t2, r2) = _timed(lambda: flex.trim_batch(machs, alts)), _timed(lambda: flex.trim_batch(machs, alts))
    t1.join()
    t2.join()
    overlap = min(r1["end"], r2["end"]) - max(r1["start"], r2["start"])
    shorter = min(r1["end"] - r1["start"], r2["end"] - r2["start"])
    assert overlap > 0.5 * shorter, (overlap, shorter)


def _batch_in_child(out: "multiprocessing.queues.Queue[object]") -> None:
    veh = waverider.Vehicle()
    t = veh.trim(8.0, 26000.0)
    Y = veh.rhs_batch(np.tile(t.x, (3000, 1)), np.tile(t.u, (3000, 1)))
    df = veh.trim_batch([7.5, 8.0, 8.5], [26000.0, 26000.0, 26000.0])
    out.put((Y.shape, bool(df["ok"].all())))


def test_batch_functions_work_in_a_forked_child(flex):
    """multiprocessing's default start method on Linux forks: a child of a process that ran the
    parallel batch functions can run them too (no worker thread outlives a call; a persistent
    pool's threads would not exist in the child, which would wait for them forever)."""
    import multiprocessing

    t = flex.trim()
    flex.rhs_batch(np.tile(t.x, (3000, 1)), np.tile(t.u, (3000, 1)))
    flex.trim_batch([7.5, 8.0], [26000.0, 26000.0])
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    p = ctx.Process(target=_batch_in_child, args=(out,))
    p.start()
    p.join(timeout=60)
    if p.is_alive():
        p.kill()
        pytest.fail("the forked child hangs in a batch function")
    assert p.exitcode == 0
    assert out.get(timeout=5) == ((3000, 11), True)


def test_rhs_batch_names_the_first_failing_row(flex):
    """Rows outside the atmosphere at the last row of one block of 256 and the first row of the
    next (blocks taken by the two threads at about the same time, so the later row fails first
    in time), and again 50 000 rows on: the error names the earliest row, as a sequential loop."""
    t = flex.trim()
    X = np.tile(t.x, (100_000, 1))
    first = 256 * 100 + 255
    for row in (first, first + 1, first + 50_000):
        X[row, 3] = -10.0
    U = np.tile(t.u, (100_000, 1))
    for _ in range(5):
        with pytest.raises(waverider.ModelError, match=rf"^row {first}: "):
            flex.rhs_batch(X, U)


def test_run_settings_are_the_clis():
    """Issue 21: waverider.simulate, envelope and validate_run check the run settings with the
    library's one validate(): the CLI's ranges, refusals and messages (without the --)."""
    # Out of range: the CLI's message without its "--".
    for kwargs, flags in [({"tolerance": 1e-300}, ["--tolerance", "1e-300"]),
                          ({"step": 29.0}, ["--step", "29"]),
                          ({"duration": 1e9}, ["--duration", "1e9"]),
                          ({"altitude": 90000.0}, ["--altitude", "90000"]),
                          ({"controller": "lqi-flexible", "rate_v": -5.0},
                           ["--controller", "lqi-flexible", "--rate-v", "-5"])]:
        cli_msg = cli_error("simulate", *flags)
        for f in (waverider.simulate, waverider.validate_run):
            with pytest.raises(ValueError) as e:
                f(**kwargs)
            assert str(e.value) == cli_msg.removeprefix("--").replace("rate-v", "rate_v"), (kwargs, cli_msg)
            assert e.value.kind == "invalid"
    # Not applicable to the run: refused, naming the setting and the value (the CLI the same).
    for kwargs, flags, want in [
            ({"rate_v": -5.0}, ["--rate-v", "-5"], "rate_v -5: applies to a tracking run only (controller 'lqi-rigid'"),
            ({"q_int_v": -1.0}, ["--q-int-v", "-1"], "q_int_v -1: applies with integral action only"),
            ({"grid_mach": "garbage"}, ["--grid-mach", "garbage"], "grid_mach garbage: applies to controller 'lqi-scheduled'"),
            ({"command": "1:2400:26000"}, ["--command", "1:2400:26000"], "command 1:2400:26000: applies to a tracking run"),
            ({"controller": "none", "q_v": 2.0}, ["--controller", "none", "--q-v", "2"], "q_v 2: applies with a controller only")]:
        assert cli_error("simulate", *flags).startswith(" ".join(flags[-2:]) + ": applies")
        with pytest.raises(ValueError, match="^" + re.escape(want)) as e:
            waverider.simulate(**kwargs)
        assert e.value.kind == "not_applicable"
    assert "tolerance 1e-300: expected a number in [1e-14, 1e-3]" == cli_error("simulate", "--tolerance", "1e-300")[2:]
    with pytest.raises(ValueError, match="unknown run setting 'rigid'"):
        waverider.validate_run(rigid=True)
    run = waverider.validate_run()
    assert (run["step"], run["duration"], run["controller"], run["steps"]) == (0.005, 30.0, "flexible", 6000)
    with pytest.raises(ValueError) as e:
        waverider.envelope(mach=(8.0, 8.0, 1.0), altitude=(90000.0, 90000.0, 1.0))
    assert str(e.value) == cli_error("envelope", "--mach", "8:8:1", "--altitude", "90000:90000:1").removeprefix("--")


def test_simulate_tracks_as_the_cli(tmp_path):
    """Issue 21, item 8: waverider.simulate has the CLI's tracking options and returns its JSON
    (the tracking metrics) and CSV (with v_ref, h_ref), bit for bit; a command as (t, v, h)
    tuples and as a file fly the same run."""
    csv = tmp_path / "run.csv"
    args = ["--controller", "lqi-flexible", "--command", "1:2422.45:26000", "--duration", "10", "--rate-v", "3"]
    rc, want, err = cli("simulate", *args, "--csv", str(csv))
    assert rc == 0, err
    df, summary = waverider.simulate(controller="lqi-flexible", command="1:2422.45:26000", duration=10.0, rate_v=3.0)
    assert summary == want
    assert set(summary["tracking"]) >= {"v_error", "h_error", "settling_time_v", "overshoot_h", "limit_bound"}
    cli_df = pd.read_csv(csv)
    assert list(df.columns) == list(cli_df.columns) and list(df.columns)[-2:] == ["v_ref", "h_ref"]
    assert np.array_equal(df.to_numpy(), cli_df.to_numpy())
    _, again = waverider.simulate(controller="lqi-flexible", command=[(1.0, 2422.45, 26000.0)], duration=10.0,
                                  rate_v=3.0)
    assert again == summary
    file = tmp_path / "command.csv"
    file.write_text("time,v,h\n1,2422.45,26000\n")
    _, from_file = waverider.simulate(controller="lqi-flexible", command_file=file, duration=10.0, rate_v=3.0)
    assert from_file == summary
    # lqi-scheduled with a grid, as --grid-mach/--grid-altitude.
    rc, want, err = cli("simulate", "--controller", "lqi-scheduled", "--grid-mach", "7.5:8.5:0.5",
                        "--grid-altitude", "25000:27000:1000", "--duration", "2")
    assert rc == 0, err
    _, got = waverider.simulate(controller="lqi-scheduled", grid_mach=(7.5, 8.5, 0.5), grid_altitude="25000:27000:1000",
                                duration=2.0)
    assert got == want


def test_settings_table_is_simulates_signature():
    """The one table of run settings (docs/cli.md; generated from the library's list and tested
    against the CLI in tests/settings.rs) names exactly the keywords of waverider.simulate."""
    import inspect
    readme = (ROOT / "docs" / "cli.md").read_text()
    table = readme.split("<!-- settings-table -->\n", 1)[1].split("<!-- /settings-table -->", 1)[0]
    keywords = [re.split(r"(?<!\\)\|", row)[2].strip().strip("`") for row in table.splitlines()[2:]]
    # model (--rigid/--flexible), weights and params are the global flags, not rows of the table
    # (as tests/settings.rs leaves --rigid, --flexible and --set out of it).
    params = set(inspect.signature(waverider.simulate).parameters) - {"weights", "params", "model"}
    assert set(keywords) == params
    for k in keywords:  # each is accepted by the native validate() (None: not given)
        waverider.validate_run(**{k: None})
    # ... and a name that is none of them is refused, even as None (a misspelt keyword).
    with pytest.raises(ValueError, match=r"^unknown run setting 'tolerence'$"):
        waverider.validate_run(tolerence=None)


def test_simulate_model_is_the_clis_rigid():
    """``model="rigid"`` is the CLI's ``--rigid``: plant and controller rigid at once, the same
    summary as ``waverider simulate --rigid``; with an explicit plant it is ambiguous."""
    df, summary = waverider.simulate(model="rigid", duration=2.0)
    df2, summary2 = waverider.simulate("rigid", "rigid", duration=2.0)
    assert same_bits(df.to_numpy(), df2.to_numpy()) and summary == summary2
    cli = cli_ok("simulate", "--rigid", "--duration", "2")
    assert {k: summary[k] for k in cli} == cli
    with pytest.raises(ValueError, match="ambiguous|together"):
        waverider.simulate(model="rigid", plant="rigid")


@pytest.mark.parametrize("command, why", [
    ("1:2400:90000", "segment 1 (1:2400:90000): reference h_ref = 90000 m is not allowed"),
    ("1:-5:26000", "segment 1 (1:-5:26000) is not allowed: expected a time >= 0, v > 0 and h finite"),
    ("5:2400:26000,2:2410:26000", "segment 2 starts at 2 s, before the previous one (5 s); times must not decrease"),
])
def test_command_profile_is_checked_before_any_run(command, why):
    """The command's rules (sim::command::check_profile, the one definition Command::new uses)
    are part of the run settings' validate(): validate_run (what a campaign calls before flying
    anything) refuses a bad profile as simulate and the CLI do, naming the segment (issue 21
    review: validate_run accepted 1:2400:90000, only the run refused it)."""
    with pytest.raises(ValueError) as e:
        waverider.validate_run(controller="lqi-flexible", command=command)
    assert str(e.value).startswith(f"command {why}"), str(e.value)
    assert cli_error("simulate", "--controller", "lqi-flexible", "--command", command).startswith(f"--command {why}")
