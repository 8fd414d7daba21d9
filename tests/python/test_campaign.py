"""examples/monte_carlo.py: a fixed-seed campaign on a LocalCluster, its settling rule, its
argument checks, the campaign spec (examples/campaigns/*.toml), the result store and the
summary's intervals. The fault tests with real processes are in test_campaign_faults.py."""
import csv
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

from waverider import campaign as monte_carlo  # noqa: E402
from waverider import fmu as fmu_loop  # noqa: E402

SCRIPT = str(ROOT / "examples" / "monte_carlo.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True, cwd=ROOT)


def test_fixed_seed_campaign(tmp_path):
    """Seed 1, 4 samples: the verdict of every run. The rigid gain loses each uncertain flexible
    plant to a detached elevator shock in the step from 0.315-0.330 s (MODEL.md §13: 0.320 s for
    the nominal plant); the flexible gain holds every one, and three of the four have settled by
    30 s by the settling rule (sample 3 still moves more than 0.1 of the scale). A change of the
    model, the controllers, the sampling or the rule changes these."""
    out = run("--runs", "4", "--workers", "1", "--seed", "1", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    rows = list(csv.DictReader(open(tmp_path / "monte_carlo.csv")))
    got = {(int(r["sample"]), r["controller"]): r for r in rows}
    assert len(rows) == 8 and len(got) == 8
    for i, t in enumerate([0.330, 0.315, 0.325, 0.315]):
        r = got[(i, "LqrRigid")]
        assert r["verdict"] == "diverged" and abs(float(r["diverged_at"]) - t) < 1e-9, r
        assert "elevator windward shock detaches" in r["reason"], r
    assert [got[(i, "LqrFlexible")]["verdict"] for i in range(4)] == ["converged"] * 3 + ["bounded"]
    for i in range(4):
        r = got[(i, "LqrFlexible")]
        # No integral action: each settles away from its own plant's trim (the sampled mach0
        # moves the start speed by up to +-49 m/s, the scale of v is 10 m/s).
        assert float(r["e_final"]) > 1.0 and float(r["peak_alpha_error"]) < 0.2, r
    # The sampled parameters are those drawn from the seed.
    for s in monte_carlo.draw(4, 1):
        r = got[(s["sample"], "LqrFlexible")]
        assert all(float(r[k]) == s[k] for k in ["m", "I_yy", "x_cg", "mach0"]), (r, s)
    # The summary: fractions with their 95 % Wilson intervals (3 of 4: [0.301, 0.954]).
    assert "LqrFlexible" in out.stdout and "0.750 [0.301, 0.954]" in out.stdout, out.stdout
    assert (tmp_path / "monte_carlo.png").stat().st_size > 10_000
    assert "runs/s" in out.stdout
    # The Parquet dataset holds the same runs as the CSV export, bit for bit.
    import pandas as pd
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert len(df) == 8
    for r in rows:
        d = df[(df["sample"] == int(r["sample"])) & (df["controller"] == r["controller"])].iloc[0]
        assert repr(float(d["x_cg"])) == r["x_cg"] and d["verdict"] == r["verdict"], (d, r)


def test_settling_rule_fails_a_drift():
    """The campaign's rule (`waverider verdict --reference settle`) on a real converged run, and
    on the same run with a slow altitude drift added: 0.1 m/s, 0.05 of the scale per 5 s window.
    Every point of the late window is within 0.1 of the end state and the late peak is below the
    early one, so the campaign's former rule passed it; a run that keeps climbing at 0.1 m/s has
    not settled."""
    s = monte_carlo.draw(4, 1)[0]
    plant = fmu_loop.Fmu("HypersonicVehicle", instance_name="plant-drift",
                         start_values={"m": s["m"], "I_yy": s["I_yy"], "x_cg": s["x_cg"], "mach0": s["mach0"],
                                       "dv0": 10.0, "dalpha0": 0.01})
    ctrl = fmu_loop.Fmu("LqrFlexible", instance_name="controller-drift")
    try:
        r = fmu_loop.run(plant, ctrl, 0.005, 30.0)
    finally:
        ctrl.close()
        plant.close()
    t, x = r["rows"][:, 0], r["rows"][:, 1:12]
    assert fmu_loop.judge(t, x, r["x_trim"], 30.0, "settle")["verdict"] == "converged"
    drifting = x.copy()
    drifting[:, 3] += 0.1 * t
    e = np.max(np.abs(drifting - drifting[-1]) / fmu_loop.SCALE, axis=1)
    late, early = e[t >= 25 - 1e-9].max(), e[(t >= 20 - 1e-9) & (t < 25 - 1e-9)].max()
    assert late <= 0.1 and late < early, (late, early)  # the former rule: "converged"
    assert fmu_loop.judge(t, drifting, r["x_trim"], 30.0, "settle")["verdict"] == "bounded"


@pytest.mark.parametrize("entry", ["script", "module"])
def test_bad_arguments_are_clear(entry):
    """examples/monte_carlo.py and `python -m waverider.campaign` (the same main) reject bad arguments."""
    def run(*args):
        cmd = [SCRIPT] if entry == "script" else ["-m", "waverider.campaign"]
        return subprocess.run([sys.executable, *cmd, *args], capture_output=True, text=True, cwd=ROOT)

    for args, msg in [(["--runs", "0"], "--runs must be >= 1"), (["--workers", "0"], "--workers must be >= 1"),
                      (["--workers", "2", "--scheduler", "tcp://x:1"], "exclude each other"),
                      (["--duration", "5"], "--duration must be >= 10"), (["--runs", "many"], "invalid int value"),
                      (["--controllers", "LqrRigid,Pid"], "--controllers unknown controller 'Pid'; allowed: LqrRigid"),
                      (["--controllers", "LqrRigid,LqrRigid"], "--controllers a controller is listed twice"),
                      (["--scenario", "climb"], "invalid choice: 'climb'"), (["--seed", "-1"], "--seed must be >= 0"),
                      (["--run-timeout", "0"], "--run-timeout must be > 0 s")]:
        out = run(*args)
        assert out.returncode == 2 and msg in out.stderr, (args, out.stderr)


def test_default_spec_is_todays_campaign():
    """examples/campaigns/default.toml draws today's samples: the former code's numpy calls
    (before the spec existed), restated here as the independent fact, for two campaign sizes."""
    spec = monte_carlo.load_spec(ROOT / "examples" / "campaigns" / "default.toml")
    camp = monte_carlo.resolve(spec, 25)
    assert (camp["seed"], camp["scenario"], camp["controllers"]) == (1, "regulate", ["LqrRigid", "LqrFlexible"])
    assert (camp["duration"], camp["step"]) == (30.0, 0.005)
    for n, seed in [(25, 1), (7, 3)]:
        rng = np.random.default_rng(seed)
        m, i_yy = rng.normal(2000.0, 60.0, n), rng.normal(5e5, 2.5e4, n)
        x_cg, mach0 = rng.uniform(-17.3, -16.3, n), rng.uniform(7.8, 8.2, n)
        got = monte_carlo.draw(n, seed)
        assert [list(s) for s in got] == [["sample", "m", "I_yy", "x_cg", "mach0"]] * n
        for i, s in enumerate(got):
            assert s == {"sample": i, "m": m[i], "I_yy": i_yy[i], "x_cg": x_cg[i], "mach0": mach0[i]}


def test_distributions():
    """Each distribution's draws: a fixed value draws nothing from the generator, a truncated
    normal stays inside its bounds and has scipy's mean, the order of the spec is the order of
    the draws."""
    from scipy.stats import truncnorm
    p = monte_carlo.parse_spec({"parameters": {
        "z_e": 1.2, "m": {"dist": "normal", "mean": 2000.0, "sd": 60.0},
        "I_yy": {"dist": "truncated_normal", "mean": 5e5, "sd": 5e4, "low": 4.9e5, "high": 6e5},
        "x_cg": {"dist": "uniform", "low": -17.0, "high": -16.5}}})["parameters"]
    a = monte_carlo.draw_arrays(p, 20000, 5)
    rng = np.random.default_rng(5)
    assert np.array_equal(a["z_e"], np.full(20000, 1.2))
    assert np.array_equal(a["m"], rng.normal(2000.0, 60.0, 20000))  # z_e took nothing
    lo, hi = (4.9e5 - 5e5) / 5e4, (6e5 - 5e5) / 5e4
    assert a["I_yy"].min() >= 4.9e5 and a["I_yy"].max() <= 6e5
    assert abs(a["I_yy"].mean() - truncnorm.mean(lo, hi, loc=5e5, scale=5e4)) < 4 * truncnorm.std(lo, hi, loc=5e5, scale=5e4) / np.sqrt(20000)
    assert a["x_cg"].min() >= -17.0 and a["x_cg"].max() < -16.5


@pytest.mark.parametrize("body, key, msg", [
    ("[parameters]\nmass = 3.0", "parameters.mass", "unknown parameter; allowed: "),
    ("seeds = 3", "seeds", "unknown key"),
    ("[parameters]\nm = { dist = \"gamma\", k = 2.0 }", "parameters.m.dist", "unknown distribution 'gamma'"),
    ("[parameters]\nm = { dist = \"normal\", mean = 2000.0, sd = 0.0 }", "parameters.m.sd", "must be > 0"),
    ("[parameters]\nm = { dist = \"normal\", mean = 2000.0 }", "parameters.m.sd", "missing"),
    ("[parameters]\nm = { dist = \"uniform\", low = 3.0, high = 2.0 }", "parameters.m.high", "must be > low"),
    ("[parameters]\nm = { dist = \"normal\", mean = 2000.0, sd = 60.0, low = 1.0 }", "parameters.m.low",
     "not a key of a normal"),
    ("[parameters]\nI_yy = { dist = \"truncated_normal\", mean = 5e5, sd = 1e3, low = 9e5, high = 1e6 }",
     "parameters.I_yy", "holds no probability"),
    # Ranges: the plant FMU's own checks (MODEL.md §11's "non-positive mass", the start values').
    ("[parameters]\nm = { dist = \"uniform\", low = -5.0, high = 10.0 }", "parameters.m.low",
     "a finite number > 0 (kg/m)"),
    ("[parameters]\nzeta = -0.01", "parameters.zeta.value", "a finite number >= 0"),
    ("[parameters]\nmach0 = { dist = \"uniform\", low = 0.5, high = 8.0 }", "parameters.mach0.low",
     "a finite Mach number > 1"),
    ("[parameters]\nh0 = { dist = \"normal\", mean = 26000.0, sd = 40000.0 }", "parameters.h0",
     "the smallest value drawn"),
    ("[parameters]\nmodes = 5", "parameters.modes.value", "0..3"),
    ("[parameters]\nmodes = { dist = \"fixed\", value = true }", "parameters.modes", "only a fixed integer"),
    ("[parameters]\nmodes = { dist = \"fixed\", value = 2, sd = 1 }", "parameters.modes", "only a fixed integer"),
    # A cross-parameter condition, per sample (waverider.Vehicle): L_n = L_v - L_f - L_a > 0.
    ("[parameters]\nL_f = { dist = \"uniform\", low = 14.0, high = 30.0 }", "parameters", "L_v - L_f - L_a"),
    ("scenario = \"climb\"", "scenario", "allowed: regulate, track"),
    ("controllers = [\"Pid\"]", "controllers", "unknown controller 'Pid'"),
    ("duration = 5.0", "duration", "must be >= 10 s"),
    # The run settings' one validate() (issue 21): 2e11 steps, and a hold of 29 s.
    ("duration = 1e9", "duration", "1000000000: expected a horizon > 0 s of at most 1e8 steps"),
    ("step = 29.0", "step", "29: expected a communication step in (0, 0.5] s"),
    ("seed = -1", "seed", "an integer >= 0"),
    ("[parameters]\nm = { dist = \"normal\", mean = 2000.0, sd = 60.0 ", "", "not valid TOML"),
])
def test_bad_spec_is_refused_before_any_run(tmp_path, body, key, msg):
    """One clear message naming the key, exit 2, and nothing written (no run started)."""
    spec = tmp_path / "bad.toml"
    spec.write_text(body + "\n")
    out = run("--spec", str(spec), "--runs", "40", "--workers", "1", "--out", str(tmp_path / "out"))
    assert out.returncode == 2, out.stdout + out.stderr
    err = out.stderr.strip().splitlines()[-1]
    assert f"campaign spec {spec}: {key}" in err and msg in err, err
    assert not (tmp_path / "out").exists()


def test_wilson_interval():
    """The summary's interval against scipy's Wilson interval (binomtest)."""
    from scipy.stats import binomtest
    for k, n in [(0, 4), (3, 4), (4, 4), (17, 100), (999, 1000), (5000, 10000)]:
        ci = binomtest(k, n).proportion_ci(0.95, method="wilson")
        lo, hi = monte_carlo.wilson(k, n)
        assert abs(lo - ci.low) < 1e-12 and abs(hi - ci.high) < 1e-12, (k, n, lo, hi, ci)


def test_store_batches_are_atomic(tmp_path):
    """A batch is visible only once renamed into place: a temporary a killed client left behind
    is neither read by pandas nor counted, and the next store removes it; rows of several
    batches read back as one table with the schema's types."""
    import pandas as pd
    camp = {"scenario": "regulate", "parameters": {"m": {"dist": "fixed", "value": 2000.0}}}
    st = monte_carlo.ResultStore(tmp_path, camp)
    row = dict(sample=0, controller="LqrRigid", m=2000.0, verdict="diverged", diverged_at=0.32, reason="x",
               peak_alpha_error=0.05, e_final=9.0)
    st.add([row])
    assert st.flush() == 1 and st.flush() == 0
    junk = tmp_path / "results.parquet" / ".part-dead-000000.parquet.tmp"
    junk.write_bytes(b"PAR1 half a batch")
    st.add([dict(row, sample=1, verdict="error", diverged_at=None, peak_alpha_error=None, e_final=None)])
    assert st.flush() == 1
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(df["sample"]) == [0, 1] and df["diverged_at"].isna().tolist() == [False, True]
    assert str(df["sample"].dtype) == "int64" and str(df["e_final"].dtype) == "float64"
    monte_carlo.ResultStore(tmp_path, camp)
    assert not junk.exists()


def test_existing_campaign_needs_resume(tmp_path):
    """A directory that holds a campaign refuses a new one without --resume, and --resume
    refuses a different campaign (naming what differs)."""
    out = run("--runs", "1", "--workers", "1", "--out", str(tmp_path), "--duration", "10", "--quiet")
    assert out.returncode == 0, out.stderr
    again = run("--runs", "1", "--workers", "1", "--out", str(tmp_path), "--duration", "10", "--quiet")
    assert again.returncode == 2 and "pass --resume" in again.stderr, again.stderr
    other = run("--runs", "1", "--workers", "1", "--out", str(tmp_path), "--seed", "2", "--resume", "--quiet")
    assert other.returncode == 2 and "seed: 1 there, 2 now" in other.stderr, other.stderr


def test_failed_task_is_not_a_result(tmp_path):
    """A task that fails as a whole (here the test hook `task`, raising in the worker; in real life
    KilledWorker or a lost connection) is not a run's result: the client submits it again up to
    RESUBMITS times, then exits with status 3 and leaves its runs missing; --resume (the fault
    gone) flies exactly those."""
    import os

    import pandas as pd
    env = dict(os.environ, WAVERIDER_CAMPAIGN_FAULT="task:1:LqrFlexible")
    args = [sys.executable, SCRIPT, "--runs", "2", "--workers", "1", "--duration", "10", "--out", str(tmp_path), "--quiet"]
    out = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, env=env)
    assert out.returncode == 3, out.stdout + out.stderr
    assert out.stderr.count("sample 1: the task failed (RuntimeError: test fault") == monte_carlo.RESUBMITS, out.stderr
    assert "error: 2 runs of 1 samples were not run" in out.stderr and "--resume" in out.stderr, out.stderr
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(zip(df["sample"], df["controller"])) == [(0, "LqrFlexible"), (0, "LqrRigid")]
    assert not (df["verdict"] == "error").any()
    again = subprocess.run(args + ["--resume"], capture_output=True, text=True, cwd=ROOT)
    assert again.returncode == 0, again.stderr
    assert "2 of 4 runs already landed, 2 to run" in again.stdout, again.stdout
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert sorted(zip(df["sample"], df["controller"])) == [(i, c) for i in (0, 1) for c in ("LqrFlexible", "LqrRigid")]


def test_run_timeout_starts_after_the_child_started():
    """The --run-timeout clock starts once the child process has answered its startup request
    (Python, the package and the FMUs loaded): a timeout shorter than that start still lets the
    first run through, while a run that takes longer than it is a timeout."""
    import time
    child = monte_carlo._Child()
    try:
        t0 = time.monotonic()
        assert child.call("ping", 0.05, warm=[("HypersonicVehicle", "plant")]) == ("ok", None)
        assert time.monotonic() - t0 > 0.05  # the start alone is longer than the timeout
        status, msg = child.call({"sample": {"sample": 0}, "controller": "LqrRigid",
                                  "cfg": {"fault": "hang:0:LqrRigid", "duration": 10.0, "step": 0.005,
                                          "scenario": "regulate"}}, 0.5)
        assert status == "timeout" and "no result within --run-timeout 0.5 s" in msg
    finally:
        child.kill()


def test_one_client_per_campaign_directory(tmp_path):
    """A second client on a --out that a live client holds is refused before it runs anything
    (its lock, DIR/.campaign.lock); rows of one key written twice are refused when read."""
    held = monte_carlo.lock_campaign(tmp_path)
    try:
        out = run("--runs", "1", "--workers", "1", "--out", str(tmp_path), "--duration", "10", "--quiet")
        assert out.returncode == 2 and "in use by another campaign client" in out.stderr, out.stderr
        assert not (tmp_path / "campaign.json").exists()
    finally:
        held.close()
    camp = {"scenario": "regulate", "parameters": {"m": {"dist": "fixed", "value": 2000.0}}}
    row = dict(sample=0, controller="LqrRigid", m=2000.0, verdict="diverged", diverged_at=0.32, reason="x",
               peak_alpha_error=0.05, e_final=9.0)
    for _ in range(2):
        st = monte_carlo.ResultStore(tmp_path, camp)
        st.add([row])
        st.flush()
    with pytest.raises(monte_carlo.ResultsError, match=r"repeated \(sample, controller\) keys, e.g. \(0, LqrRigid\)"):
        st.read()


def test_resume_compares_the_order_of_the_parameters():
    """The spec's parameter order is the draw order: a reordered [parameters] is another campaign."""
    a = {"parameters": {"m": {"dist": "normal", "mean": 2000.0, "sd": 60.0},
                        "x_cg": {"dist": "uniform", "low": -17.3, "high": -16.3}}}
    b = {"parameters": dict(reversed(list(a["parameters"].items())))}
    assert a == b and monte_carlo._compare(a, b) == ["parameters"] and monte_carlo._compare(a, a) == []
    # ... and it draws other samples.
    assert monte_carlo.draw(3, 1, a["parameters"])[0]["m"] != monte_carlo.draw(3, 1, b["parameters"])[0]["m"]


def test_no_trim_is_decided_by_the_librarys_error_kind():
    """A plant whose initialization fails for want of a trim (Mach 25 at 26 km) is "no trim",
    decided by the library's NoTrimError for the same start (not by the FMU's message text),
    with the plant FMU's message as the reason; a start that trims is not."""
    cache = {}
    cfg = {"duration": 10.0, "step": 0.005, "scenario": "regulate", "engine": "fmu"}
    try:
        r = monte_carlo.fly(cache, {"sample": 0, "mach0": 25.0}, "LqrRigid", cfg)
        assert r["verdict"] == "no trim" and "initial trim failed: no trim at Mach 25" in r["reason"], r
        assert monte_carlo._no_trim({}, {"mach0": 8.0, "h0": 26000.0}) is False
        assert monte_carlo._no_trim({}, {"mach0": 25.0, "h0": 26000.0}) is True
    finally:
        for f in cache.values():
            f.close()


def test_corrupt_campaign_record_is_refused(tmp_path):
    """--resume on a directory whose campaign.json is not a campaign record: a clear error, no traceback."""
    (tmp_path / "campaign.json").write_text('{"runs": 4}\n')
    out = run("--runs", "1", "--workers", "1", "--out", str(tmp_path), "--resume", "--quiet")
    assert out.returncode == 2 and "is not a campaign record (expected the keys runs, seed" in out.stderr, out.stderr
    assert "Traceback" not in out.stderr


def test_block_size_follows_the_measured_run_time():
    """A task's block (issue 27): one sample until a task has reported its time, then about
    TASK_SECONDS of flying, capped by MAX_BLOCK and by a quarter of each worker's share of what
    is queued; WAVERIDER_CAMPAIGN_BLOCK fixes it."""
    from waverider.campaign.cli import MAX_BLOCK, TASK_SECONDS, block_size
    assert block_size(None, 10_000, 2) == 1
    # 0.1 s per sample (LqrRigid + LqrFlexible): TASK_SECONDS of it.
    assert block_size(0.1, 10_000, 2) == int(TASK_SECONDS / 0.1) == 20
    # Fast samples: the cap.
    assert block_size(1e-5, 10**6, 2) == MAX_BLOCK
    # The end of a campaign: 40 queued on 2 workers leave blocks of 5 (4 tasks per worker).
    assert block_size(0.01, 40, 2) == 5
    assert block_size(0.01, 3, 2) == 1
    # Slow samples (longer than TASK_SECONDS): one per task.
    assert block_size(5.0, 10_000, 2) == 1
    assert block_size(0.1, 10_000, 2, fixed=3) == 3
