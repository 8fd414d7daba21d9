"""The campaign's per-run cost beyond the flight itself (issue 15), measured piece by piece on
the default spec's first samples, in one process (medians of --repeat):

* FMU load: instantiating the plant and both controllers (what each worker's child process does
  once, on its first run);
* reset: fmi2Reset plus the initialization with the sample's start values (the plant's trim);
* flight and verdict: the Gauss-Seidel loop (waverider.fmu.run) and waverider.fmu.judge, for
  LqrFlexible (30 s) and LqrRigid (diverges at about 0.33 s);
* child round trip: one request/answer through the worker's child process (pickle over a pipe);
* result write: one batch file of 1 and of 256 rows (Parquet, fsync, rename, directory fsync).

usage: python examples/bench_campaign.py [--repeat N]
"""
import argparse
import statistics
import tempfile
import time

from waverider import campaign
from waverider import fmu as fmu_loop


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    camp = campaign.resolve(campaign.load_spec(campaign.DEFAULT_SPEC), a.repeat)
    samples = campaign.draw(a.repeat, camp["seed"], camp["parameters"])
    cfg: campaign.RunConfig = {"duration": camp["duration"], "step": camp["step"], "scenario": camp["scenario"]}
    med: dict[str, list[float]] = {}

    def rec(name: str, dt: float) -> None:
        med.setdefault(name, []).append(dt)

    for _ in range(a.repeat):
        t = time.perf_counter()
        fmus = [fmu_loop.Fmu(n, instance_name=f"bench-{n}") for n in ["HypersonicVehicle", *camp["controllers"]]]
        rec("FMU load (plant + 2 controllers)", time.perf_counter() - t)
        for f in fmus:
            f.close()
    cache: dict[str, fmu_loop.Fmu] = {}
    campaign.fly(cache, samples[0], "LqrFlexible", cfg)  # load once
    plant = cache["HypersonicVehicle"]
    start = campaign.scenario_defaults("regulate")["start"]
    for s in samples:
        params = {k: v for k, v in s.items() if k != "sample"}
        t = time.perf_counter()
        plant.restart(dict(start, **params))
        rec("reset + initialization (trim)", time.perf_counter() - t)
        for name in camp["controllers"]:
            ctrl = campaign._fmu(cache, name, "controller")
            plant.restart(dict(start, **params))
            ctrl.restart({})
            t = time.perf_counter()
            r = fmu_loop.run(plant, ctrl, cfg["step"], cfg["duration"], stop_at_threshold=True)
            rec(f"flight {name}", time.perf_counter() - t)
            t = time.perf_counter()
            rows = r["rows"]
            fmu_loop.judge(rows[:, 0], rows[:, 1:12], r["x_trim"], cfg["duration"], "settle", r["discard"])
            rec(f"verdict {name}", time.perf_counter() - t)
    child = campaign._Child()
    child.call("ping", None)
    for _ in range(50 * a.repeat):
        t = time.perf_counter()
        child.call("ping", None)
        rec("child round trip", time.perf_counter() - t)
    child.kill()
    row = campaign.fly(cache, samples[0], "LqrRigid", cfg)
    with tempfile.TemporaryDirectory() as d:
        st = campaign.ResultStore(d, camp)
        for n in (1, 256):
            for _ in range(a.repeat):
                st.add([dict(row, sample=i) for i in range(n)])
                t = time.perf_counter()
                st.flush()
                rec(f"result write, batch of {n}", time.perf_counter() - t)
    for k, v in med.items():
        print(f"{k:40s} {statistics.median(v) * 1e3:9.3f} ms  (median of {len(v)})")


if __name__ == "__main__":
    main()
