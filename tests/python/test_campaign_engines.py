"""The campaign's two engines (issue 27): `native` (the library's loop, waverider._native) and
`fmu` (the FMUs in fmpy) give bit-identical rows on a fixed seed, for both scenarios and every
controller the campaign flies, including a plant without a trim and runs that end at the plant's
Discard; and a run's memory does not grow with its horizon (rows kept) nor a worker's with the
number of runs (resident memory)."""
import math

import numpy as np
import pytest

import waverider
from waverider import _native
from waverider import campaign
from waverider import fmu as fmu_loop

SPEC = {"seed": 3, "parameters": {
    "m": {"dist": "normal", "mean": 2000.0, "sd": 60.0},
    "x_cg": {"dist": "uniform", "low": -17.3, "high": -16.3},
    "mach0": {"dist": "truncated_normal", "mean": 8.0, "sd": 0.1, "low": 7.8, "high": 8.2}}}
#: Short horizons: the verdict's two windows (regulate), the step at t = 1 s and its first 11 s (track).
DURATION = {"regulate": 10.0, "track": 12.0}


def samples(n):
    s = campaign.draw(n, SPEC["seed"], SPEC["parameters"])
    # And a plant without a trim at its start (Mach 25 at 26 km): "no trim" with the library's reason.
    return s + [{"sample": n, "m": 2000.0, "x_cg": -16.8, "mach0": 25.0}]


def fly_both(scenario, controller, n):
    cfg = {"duration": DURATION[scenario], "step": 0.005, "scenario": scenario}
    rows = {}
    for engine in campaign.ENGINES:
        cache = {}
        try:
            rows[engine] = [campaign.fly(cache, s, controller, dict(cfg, engine=engine)) for s in samples(n)]
        finally:
            for k, f in cache.items():
                if k != "native":
                    f.close()
    return rows


def same(a, b):
    """Bit for bit (repr of a float is its shortest round trip; None and NaN compare by repr)."""
    assert a.keys() == b.keys()
    return all(repr(a[k]) == repr(b[k]) for k in a if k != "engine")


@pytest.mark.parametrize("scenario", campaign.SCENARIOS)
@pytest.mark.parametrize("controller", campaign.KNOWN_CONTROLLERS)
def test_engines_give_bit_identical_rows(scenario, controller):
    rows = fly_both(scenario, controller, 3)
    for nat, fmu in zip(rows["native"], rows["fmu"]):
        assert nat["engine"] == "native" and fmu["engine"] == "fmu"
        assert same(nat, fmu), (nat, fmu)
    verdicts = [r["verdict"] for r in rows["native"]]
    assert verdicts[-1] == "no trim" and "initial trim failed: no trim at Mach 25" in rows["native"][-1]["reason"]
    flown = rows["native"][:-1]
    if controller == "LqrRigid":
        # The rigid gain loses each flexible plant at the plant's Discard (a detached elevator shock).
        assert all(r["verdict"] == "diverged" and "shock detaches" in r["reason"] for r in flown), flown
    else:
        assert all(r["verdict"] in ("bounded", "converged") and r["peak_alpha_error"] > 0 for r in flown), flown
    if scenario == "track":
        # The tracking columns are filled (final |v - v_ref|, |h - h_ref|).
        assert all(math.isfinite(r["v_error"]) and math.isfinite(r["h_error"]) for r in flown), flown


def test_an_unknown_engine_is_refused_naming_the_allowed_ones():
    with pytest.raises(campaign.SpecError, match=r"engine: unknown engine 'gpu'; allowed: native, fmu"):
        campaign.parse_spec({"engine": "gpu"})
    camp = campaign.resolve(campaign.parse_spec({"parameters": {}}), 1, engine="fmu")
    assert camp["engine"] == "fmu" and campaign.resolve(campaign.parse_spec({}), 1)["engine"] == "native"
    with pytest.raises(campaign.SpecError, match=r"--engine unknown engine 'FMU'"):
        campaign.resolve(campaign.parse_spec({}), 1, engine="FMU")
    assert campaign.columns(camp)[-1] == "engine"


def start_of(scenario, **over):
    return dict(campaign.scenario_defaults(scenario)["start"], **over)


@pytest.mark.parametrize("scenario,controller", [("regulate", "LqrFlexible"), ("track", "LqiScheduled")])
def test_a_run_keeps_rows_independent_of_its_horizon(scenario, controller):
    """The native engine's run holds at most the rule's two windows (2 x 5 s / 5 ms = 2000 rows, +
    3 for the peak, the last row before them and the divergence), plus for track the same about
    the reference path and the rows waiting for its next trim (1 s): the same for 30 s and 120 s."""
    eng = _native._NativeCampaign()
    kept = []
    for duration in (30.0, 120.0):
        out = eng.fly(controller, {}, start_of(scenario), scenario, duration, 0.005)
        assert out["status"] == "ok" and out["verdict"] in ("converged", "bounded"), out
        kept.append(out["kept_rows"])
    windows = 2001 + 2
    assert kept[0] == kept[1] <= (windows if scenario == "regulate" else 2 * windows + 201), kept


def test_the_reduction_equals_the_judgement_of_every_row():
    """The FMU engine's reducer (the rows as they come) gives the verdict of every row judged at
    the end (waverider.fmu.judge, and for track the whole reference path), bit for bit: a 60 s
    regulate run and a 30 s track run."""
    cache = {}
    try:
        for scenario, controller, duration in (("regulate", "LqrFlexible", 60.0), ("track", "LqiScheduled", 30.0)):
            s = {"sample": 0, "m": 2030.0, "x_cg": -16.9}
            reduced = campaign.fly(cache, s, controller, {"duration": duration, "step": 0.005, "scenario": scenario,
                                                          "engine": "fmu"})
            plant, ctrl = cache["HypersonicVehicle"], cache[controller]
            start = start_of(scenario, m=2030.0, x_cg=-16.9)
            plant.restart(start)
            ctrl.restart({})
            command = None
            if scenario == "track":
                command = cache["Command"]
                command.restart(_command_start(plant))
            r = fmu_loop.run(plant, ctrl, 0.005, duration, stop_at_threshold=True, command=command)
            rows = r["rows"]
            assert len(rows) == round(duration / 0.005) + 1
            if scenario == "track":
                veh = waverider.Vehicle(m=2030.0, x_cg=-16.9)
                x_r = veh._reference_path(start["mach0"], start["h0"], rows[:, 0], rows[:, 14], rows[:, 15])
                j = fmu_loop.judge(rows[:, 0], rows[:, 1:12] - x_r, np.zeros(11), duration, "trim", None)
            else:
                j = fmu_loop.judge(rows[:, 0], rows[:, 1:12], r["x_trim"], duration, "settle", None)
            for k in ("verdict", "peak_alpha_error", "e_final", "diverged_at"):
                assert repr(reduced[k]) == repr(j[k]), (scenario, k, reduced[k], j[k])
    finally:
        for f in cache.values():
            f.close()


def _command_start(plant):
    a = fmu_loop.scenario()["track"]["a"]
    v_trim, h_start = plant.get(["v_trim", "h0"])
    seg = {"segments": len(a["profile"]), "v0": float(v_trim), "h0": float(h_start), **a["shaping"]}
    for k, s in enumerate(a["profile"], 1):
        seg.update({f"time_{k}": s["time"], f"v_{k}": s["v"], f"h_{k}": s["h"]})
    return seg


def rss_mb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024


def test_a_worker_does_not_grow_with_the_number_of_runs():
    """The run process's resident memory after 20 native runs and after 200 more (10 s each, the
    rows reduced as they come): it grows by less than 4 MB (the rows of the 200 runs would take
    200 x 2001 x 14 x 8 B = 45 MB if they were kept)."""
    cache = {}
    cfg = {"duration": 10.0, "step": 0.005, "scenario": "regulate", "engine": "native"}
    draw = campaign.draw(220, 5, SPEC["parameters"])
    for s in draw[:20]:
        campaign.fly(cache, s, "LqrFlexible", cfg)
    before = rss_mb()
    for s in draw[20:]:
        campaign.fly(cache, s, "LqrFlexible", cfg)
    grown = rss_mb() - before
    print(f"resident memory {before:.1f} MB after 20 runs, +{grown:.2f} MB after 200 more")
    assert grown < 4.0, grown
