"""FMI Cross-Check artifacts for every waverider FMU, both standards and both interfaces (issue 13):

    dist/cross-check/fmus/<2.0|3.0>/<cs|me>/<platform>/waverider/<version>/<Model>/
        <Model>.fmu, <Model>_ref.csv, <Model>_in.csv, <Model>_ref.opt, ReadMe.md
    dist/cross-check/results/<2.0|3.0>/<cs|me>/<platform>/fmpy/<fmpy version>/waverider/<version>/<Model>/
        <Model>_out.csv, passed (when fmpy's validate_result finds no problem)

The experiments are the ones each FMU carries (FMI-LS-REF, issue 24; fmu-build/src/ls_ref.rs, the one
definition): the plant's `cross-check` (1 s open loop from the trim, constant inputs phi = 0.30,
delta_e = 0.58 rad; its reference the native simulator, `waverider simulate --controller none
--inputs`) and the regulators' `smoke-test` (that plant trajectory as input; the reference the
library's law, u* + K (x - x*) limited, in the FMU's Co-Simulation timing). Both run at the default
parameters (the Cross-Check format has no parameter set). Start, stop, step and RelTol come from the
experiment's keys. The importer is fmpy (simulate_fmu; ME with CVode).
Usage: python examples/cross_check.py [--out dist/cross-check] (after `make fmus`)."""
import argparse
import pathlib
import shutil
import sys

import fmpy
import numpy as np
import numpy.typing as npt
from fmpy import simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.util import read_ref_opt_file, write_csv

from waverider import fmu as fmu_loop
from waverider import ls_ref

VERSION = "0.1.0"
PLATFORM = {"2.0": "linux64", "3.0": "x86_64-linux"}
# The FMU and the name of its experiment the cross-check runs (at the default parameters).
EXPERIMENTS = {"HypersonicVehicle": "cross-check", "LqrRigid": "smoke-test", "LqrFlexible": "smoke-test"}


def fmu_path(name: str, version: str) -> pathlib.Path:
    return fmu_loop.DIST / f"{name}.fmu" if version == "2.0" else fmu_loop.DIST / "fmi3" / f"{name}.fmu"


def experiment(name: str) -> ls_ref.Experiment:
    """The FMI 2.0 FMU's experiment of EXPERIMENTS (the FMI 3.0 FMU carries the same files)."""
    (e,) = [e for e in ls_ref.experiments(fmu_path(name, "2.0")) if e.name == EXPERIMENTS[name]]
    if e.keys["parameterSet"] != "default.ssv" or e.input is None:
        raise SystemExit(f"{name}: experiment {e.name} needs default parameters and an input for the cross-check")
    return e


def made_by(name: str) -> str:
    (r,) = [r for r in ls_ref.manifest(fmu_path(name, "2.0")) if r.source == f"{EXPERIMENTS[name]}_ref.csv"]
    return r.description


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(fmu_loop.DIST / "cross-check"))
    out = pathlib.Path(ap.parse_args().out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    exps = {name: experiment(name) for name in EXPERIMENTS}
    refs: dict[str, tuple[npt.NDArray[np.void], npt.NDArray[np.void]]] = {}
    for name, e in exps.items():
        assert e.input is not None
        refs[name] = (e.input, e.reference)
    problems = []
    for version in ["2.0", "3.0"]:
        for kind in ["cs", "me"]:
            for name, (inp, ref) in refs.items():
                d = out / "fmus" / version / kind / PLATFORM[version] / "waverider" / VERSION / name
                d.mkdir(parents=True)
                shutil.copy(fmu_path(name, version), d / f"{name}.fmu")
                write_csv(str(d / f"{name}_in.csv"), inp)
                write_csv(str(d / f"{name}_ref.csv"), ref)
                e = exps[name]
                (d / f"{name}_ref.opt").write_text(
                    f"StartTime,{e.start}\nStopTime,{e.stop}\nStepSize,{e.step}\nRelTol,{e.keys['relativeTolerance']}\n")
                (d / "ReadMe.md").write_text(
                    f"# {name} (waverider {VERSION}, FMI {version}, {kind.upper()})\n\n"
                    f"Written by `python examples/cross_check.py` from the FMU's FMI-LS-REF experiment "
                    f"`{e.name}` (extra/org.fmi-standard.fmi-ls-ref/{e.name}.csv). Reference: {made_by(name)}.\n")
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
                problem = validate_result(result=res, reference=ref, t_start=e.start, t_stop=e.stop)
                if problem is None:
                    (r / "passed").write_text("")
                else:
                    problems.append(f"{r}: {problem}")
                print(f"FMI {version} {kind} {name}: {'passed' if problem is None else problem}")
    if problems:
        sys.exit("\n".join(problems))


if __name__ == "__main__":
    main()
