"""--scenario track (issue 12, item 3): the default campaign's uncertain plants fly issue 11's
scenario (a) through the Command and LqiScheduled FMUs; the scheduled LQI ends every run that does
not diverge within scenario (a)'s steady-state thresholds, the regulator (LqrFlexible) leaves the
offset of the command it ignores; the verdict is the CLI's tracking verdict (from x_r(t))."""
import subprocess
import sys

import pandas as pd

from conftest import ROOT


def test_track_campaign(tmp_path, waverider):
    sc = waverider("scenario")["track"]
    out = subprocess.run([sys.executable, "-m", "waverider.campaign", "--spec", str(ROOT / "examples" / "campaigns" / "track.toml"),
                          "--runs", "4", "--workers", "2", "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    df = pd.read_parquet(tmp_path / "results.parquet")
    assert len(df) == 8 and set(df["controller"]) == {"LqrFlexible", "LqiScheduled"}
    lqi = df[df["controller"] == "LqiScheduled"]
    reg = df[df["controller"] == "LqrFlexible"]
    # The verdict is measured from the reference path x_r(t), as `waverider simulate --command`:
    # the LQI is at the commanded condition (converged, e_final against the trim at the final
    # command within the rule's 0.1), the regulator is not.
    assert (lqi["verdict"] == "converged").all() and (lqi["e_final"] <= 0.1).all(), lqi
    assert (reg["verdict"] != "converged").all() and (reg["e_final"] > 1.0).all(), reg
    assert (lqi["v_error"] <= sc["steady_v"]).all() and (lqi["h_error"] <= sc["steady_h"]).all(), lqi
    # The regulator holds its design trim: the +600 m (and the speed step) stay as an offset.
    assert (reg["h_error"] > 100).all(), reg
    assert "tracked" in out.stdout and "LqiScheduled" in out.stdout


def test_track_verdict_is_the_clis(waverider):
    """The nominal plant's track run (LqiScheduled, scenario (a)) has the verdict and e_final of
    `waverider simulate --controller lqi-scheduled --command` (judged from x_r(t) by the CLI),
    and the same final tracking errors (the native engine; the fmu engine's rows are the same,
    test_campaign_engines.py)."""
    from waverider import campaign, fmu
    a = fmu.scenario()["track"]["a"]
    (p,) = a["profile"]
    cache = {}
    r = campaign.fly(cache, {"sample": 0}, "LqiScheduled", {"duration": a["horizon"], "step": 0.005, "scenario": "track"})
    cli = waverider("simulate", "--controller", "lqi-scheduled", "--command", f"{p['time']!r}:{p['v']!r}:{p['h']!r}",
                    "--duration", str(a["horizon"]))
    assert r["verdict"] == cli["verdict"] == "converged", (r, cli["verdict"])
    assert abs(r["e_final"] - cli["e_final"]) <= 1e-9, (r["e_final"], cli["e_final"])
    assert abs(r["v_error"] - cli["tracking"]["v_error"]) <= 1e-9 and abs(r["h_error"] - cli["tracking"]["h_error"]) <= 1e-7
