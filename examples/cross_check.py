"""FMI Cross-Check artifacts for every waverider FMU, both standards and both interfaces (issue 13):

    dist/cross-check/fmus/<2.0|3.0>/<cs|me>/<platform>/waverider/<version>/<Model>/
        <Model>.fmu, <Model>_ref.csv, <Model>_in.csv, <Model>_ref.opt, ReadMe.md
    dist/cross-check/results/<2.0|3.0>/<cs|me>/<platform>/fmpy/<fmpy version>/waverider/<version>/<Model>/
        <Model>_out.csv, passed (when fmpy's validate_result finds no problem)

The reference of the plant is the native simulator (`waverider simulate --controller none --inputs`,
the exporting tool's own result; 1 s open loop from the trim, constant inputs phi = 0.30,
delta_e = 0.58 rad). The controllers' input
is that plant trajectory and their reference is the FMI 2.0 Co-Simulation FMU through fmpy (there is no
native open-loop controller command). The importer is fmpy (simulate_fmu; ME with CVode).
Usage: python examples/cross_check.py [--out dist/cross-check] (after `make fmus`)."""
import argparse
import pathlib
import shutil
import subprocess
import sys

import fmpy
import numpy as np
import numpy.typing as npt
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.util import read_ref_opt_file, write_csv

from waverider import fmu as fmu_loop

ROOT = pathlib.Path(__file__).resolve().parents[1]
VERSION = "0.1.0"
PLATFORM = {"2.0": "linux64", "3.0": "x86_64-linux"}
START, STOP, STEP, RELTOL = 0.0, 1.0, 0.005, 1e-6
# Cross-check runs use the FMU's default start values, so the plant starts at its trim (no
# perturbation) and is driven off it by constant inputs near the trim (0.2913, 0.5738).
INPUT = (0.30, 0.58)


def fmu_path(name: str, version: str) -> pathlib.Path:
    return fmu_loop.DIST / f"{name}.fmu" if version == "2.0" else fmu_loop.DIST / "fmi3" / f"{name}.fmu"


def plant_inputs() -> npt.NDArray[np.void]:
    # Constant, off-trim inputs from the start (a step inside the run would leave the instant of
    # the switch to each importer's input convention).
    rows = [(START, *INPUT), (STOP, *INPUT)]
    return np.array(rows, dtype=[("time", float), ("phi", float), ("delta_e", float)])


def native_plant(inputs: npt.NDArray[np.void], tmp: pathlib.Path) -> npt.NDArray[np.void]:
    csv_in, csv_out = tmp / "in.csv", tmp / "native.csv"
    # The native simulator takes a table of sample-and-hold rows (time, phi, delta_e).
    rows = [(START, *INPUT)]
    np.savetxt(csv_in, np.array(rows), delimiter=",", header="time,phi,delta_e", comments="")
    subprocess.run([str(ROOT / "target" / "release" / "waverider"), "simulate", "--plant", "flexible", "--controller",
                    "none", "--inputs", str(csv_in), "--step", repr(STEP), "--duration", repr(STOP), "--dv0", "0",
                    "--dalpha0", "0", "--csv", str(csv_out), "--json"], check=True, capture_output=True)
    data = np.genfromtxt(csv_out, delimiter=",", names=True)
    return np.array(list(zip(data["time"], *[data[s] for s in fmu_loop.STATES])),
                    dtype=[("time", float)] + [(s, float) for s in fmu_loop.STATES])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(fmu_loop.DIST / "cross-check"))
    out = pathlib.Path(ap.parse_args().out)
    shutil.rmtree(out, ignore_errors=True)
    tmp = out / "tmp"
    tmp.mkdir(parents=True)
    u = plant_inputs()
    plant_ref = native_plant(u, tmp)
    ctrl_in = plant_ref
    refs = {"HypersonicVehicle": (u, plant_ref)}
    for c in ["LqrRigid", "LqrFlexible"]:
        r = simulate_fmu(str(fmu_path(c, "2.0")), start_time=START, stop_time=STOP, output_interval=STEP,
                         input=ctrl_in, output=fmu_loop.INPUTS)
        refs[c] = (ctrl_in, r)
    problems = []
    for version in ["2.0", "3.0"]:
        for kind in ["cs", "me"]:
            for name, (inp, ref) in refs.items():
                d = out / "fmus" / version / kind / PLATFORM[version] / "waverider" / VERSION / name
                d.mkdir(parents=True)
                shutil.copy(fmu_path(name, version), d / f"{name}.fmu")
                write_csv(str(d / f"{name}_in.csv"), inp)
                write_csv(str(d / f"{name}_ref.csv"), ref)
                (d / f"{name}_ref.opt").write_text(
                    f"StartTime,{START}\nStopTime,{STOP}\nStepSize,{STEP}\nRelTol,{RELTOL}\n")
                (d / "ReadMe.md").write_text(
                    f"# {name} (waverider {VERSION}, FMI {version}, {kind.upper()})\n\n"
                    f"Written by `python examples/cross_check.py`. Reference: "
                    + ("the native simulator `waverider simulate --controller none --inputs` (from the trim, constant inputs)."
                       if name == "HypersonicVehicle" else
                       "the FMI 2.0 Co-Simulation FMU in fmpy, with the plant's reference trajectory as input.")
                    + "\n")
                opt = read_ref_opt_file(str(d / f"{name}_ref.opt"))
                assert ref.dtype.names is not None  # a structured array: time, then the outputs
                kw = dict(start_time=opt["StartTime"], stop_time=opt["StopTime"], output_interval=opt["StepSize"],
                          input=inp, output=list(ref.dtype.names[1:]))
                if kind == "me":
                    kw.update(fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10)
                else:
                    kw.update(fmi_type="CoSimulation")
                res = simulate_fmu(str(d / f"{name}.fmu"), **kw)
                r = out / "results" / version / kind / PLATFORM[version] / "fmpy" / fmpy.__version__ / "waverider" / VERSION / name
                r.mkdir(parents=True)
                write_csv(str(r / f"{name}_out.csv"), res)
                problem = validate_result(result=res, reference=ref, t_start=START, t_stop=STOP)
                if problem is None:
                    (r / "passed").write_text("")
                else:
                    problems.append(f"{r}: {problem}")
                print(f"FMI {version} {kind} {name}: {'passed' if problem is None else problem}")
    shutil.rmtree(tmp)
    if problems:
        sys.exit("\n".join(problems))


if __name__ == "__main__":
    main()
