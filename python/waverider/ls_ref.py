"""FMI-LS-REF (issue 24): read the reference files a waverider FMU carries and replay its
experiments from the archive alone.

Every FMU holds ``extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml`` naming its parameter
sets (SSV), its experiments (``<name>.csv``, two columns ``key,value``), their inputs
(``<name>_in.csv``) and reference results (``<name>_ref.csv``), and, in the plant, its FMU state
at trim. docs/fmi-ls-ref.md describes the form; fmu-build (fmu-build/src/ls_ref.rs) writes it.

>>> from waverider import ls_ref
>>> for e in ls_ref.experiments("dist/HypersonicVehicle.fmu"):
...     worst = ls_ref.mismatch(ls_ref.replay_fmpy("dist/HypersonicVehicle.fmu", e), e)
...     print(e.name, worst.ratio <= 1.0)
"""
from __future__ import annotations

import csv
import io
import posixpath
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np
import numpy.typing as npt

DIR = "extra/org.fmi-standard.fmi-ls-ref"
MANIFEST = f"{DIR}/fmi-ls-manifest.xml"
PathLike = Union[str, Path]


@dataclass
class Related:
    """One ``<Related>`` of the manifest; ``path`` is its ``source`` resolved in the archive."""
    type: str
    source: str
    role: str
    description: str
    path: str
    labels: list[str] = field(default_factory=list)


def resolve(source: str) -> str:
    """The archive path of a relative ``source`` (relative to the manifest's folder)."""
    return posixpath.normpath(posixpath.join(DIR, source))


def manifest(fmu: PathLike) -> list[Related]:
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read(MANIFEST))
    out = []
    for r in root.findall("Related"):
        source = r.get("source", "")
        out.append(Related(type=r.get("type", "application/octet-stream"), source=source, role=r.get("role", ""),
                           description=r.get("description", ""), path=resolve(source),
                           labels=[lab.get("name", "") for lab in r.findall("Label")]))
    return out


def read_ssv(data: bytes) -> dict[str, Any]:
    """An SSV parameter set as {name: value} (Real float, Integer int, Boolean bool, Enumeration
    the item name)."""
    ns = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    out: dict[str, Any] = {}
    for p in ET.fromstring(data).findall("ssv:Parameters/ssv:Parameter", ns):
        (v,) = list(p)
        tag, value = v.tag.split("}")[1], v.get("value", "")
        parse: dict[str, Callable[[str], Any]] = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true",
                                                   "Enumeration": str}
        out[p.get("name", "")] = parse[tag](value)
    return out


def read_csv(data: bytes) -> npt.NDArray[np.void]:
    """A CSV with a header (time first) as a structured array, as fmpy's inputs and results."""
    rows = list(csv.reader(io.StringIO(data.decode())))
    names = rows[0]
    values = [tuple(float(x) for x in r) for r in rows[1:] if r]
    return np.array(values, dtype=[(n, np.float64) for n in names])


@dataclass
class Experiment:
    name: str
    role: str
    keys: dict[str, str]
    parameters: dict[str, Any]
    input: Optional[npt.NDArray[np.void]]
    reference: npt.NDArray[np.void]
    nominals: dict[str, float]

    @property
    def start(self) -> float:
        return float(self.keys["startTime"])

    @property
    def stop(self) -> float:
        return float(self.keys["stopTime"])

    @property
    def step(self) -> float:
        return float(self.keys["stepSize"])

    @property
    def tolerance(self) -> float:
        return float(self.keys["tolerance"])

    @property
    def outputs(self) -> list[str]:
        names = self.reference.dtype.names
        assert names is not None
        return list(names[1:])


def _nominals(z: zipfile.ZipFile) -> dict[str, float]:
    """Every variable's nominal from modelDescription.xml (1 where none), FMI 2.0 or 3.0."""
    root = ET.fromstring(z.read("modelDescription.xml"))
    out: dict[str, float] = {}
    for v in root.iter():
        name = v.get("name")
        if v.tag == "ScalarVariable" and name:
            real = v.find("Real")
            out[name] = float(real.get("nominal", "1")) if real is not None else 1.0
        elif v.tag in ("Float64", "Float32") and name and v.get("valueReference") is not None:
            out[name] = float(v.get("nominal", "1"))
    return out


def experiments(fmu: PathLike) -> list[Experiment]:
    """The FMU's experiments (every ``<Related>`` whose role is ``experiment`` or
    ``experiment/...``), each with its parameter set, input and reference read from the archive."""
    out = []
    with zipfile.ZipFile(fmu) as z:
        nominals = _nominals(z)
        for r in manifest(fmu):
            if r.role.split("/")[0] != "experiment":
                continue
            rows = list(csv.reader(io.StringIO(z.read(r.path).decode())))
            assert rows[0] == ["key", "value"], f"{r.path}: header {rows[0]}"
            keys = {k: v for k, v in rows[1:]}
            base = posixpath.dirname(r.path)

            def at(key: str) -> str:  # the files beside the experiment
                return posixpath.join(base, keys[key])

            out.append(Experiment(
                name=posixpath.splitext(posixpath.basename(r.path))[0], role=r.role, keys=keys,
                parameters=read_ssv(z.read(at("parameterSet"))),
                input=read_csv(z.read(at("input"))) if "input" in keys else None,
                reference=read_csv(z.read(at("reference"))), nominals=nominals))
    return out


def start_values(fmu: PathLike, e: Experiment) -> dict[str, Any]:
    """The parameter set as fmpy start values (an enumeration item by its value)."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu))
    items = {t.name: {i.name: int(i.value) for i in t.items} for t in md.typeDefinitions if t.type == "Enumeration"}
    types = {v.name: v for v in md.modelVariables}
    out = {}
    for name, value in e.parameters.items():
        v = types[name]
        if v.type == "Enumeration" and isinstance(value, str):
            assert v.declaredType is not None
            value = items[v.declaredType.name][value]
        out[name] = value
    return out


def replay_fmpy(fmu: PathLike, e: Experiment) -> npt.NDArray[np.void]:
    """Run the experiment in fmpy (Co-Simulation, as the experiment says) from the archive alone."""
    from fmpy import simulate_fmu

    assert e.keys["fmiType"] == "CoSimulation", e.keys
    return simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=e.start, stop_time=e.stop,  # type: ignore[no-any-return]
                        output_interval=e.step, start_values=start_values(fmu, e), input=e.input, output=e.outputs)


@dataclass
class Mismatch:
    """The largest |y - y_ref| / nominal over the reference's rows and columns, in units of the
    experiment's tolerance (``ratio <= 1`` matches), with where it is."""
    ratio: float
    column: str
    time: float


def mismatch(result: npt.NDArray[np.void], e: Experiment, time_column: str = "time") -> Mismatch:
    """Compare a host's result (a structured array with the reference's column names and a time
    column) at the reference's rows: each reference time must be a result time (within 1e-9 s)."""
    t_ref = e.reference["time"]
    t = np.asarray(result[time_column], dtype=np.float64)
    idx = np.searchsorted(t, t_ref - 1e-9)
    if np.any(idx >= len(t)) or not np.allclose(t[np.minimum(idx, len(t) - 1)], t_ref, rtol=0.0, atol=1e-9):
        raise ValueError(f"{e.name}: the result's times ({t[0]} .. {t[-1]}, {len(t)} rows) do not hold every reference "
                         f"time ({t_ref[0]} .. {t_ref[-1]}, {len(t_ref)} rows)")
    worst = Mismatch(0.0, "", 0.0)
    for c in e.outputs:
        err = np.abs(np.asarray(result[c], dtype=np.float64)[idx] - e.reference[c]) / (e.nominals.get(c, 1.0) * e.tolerance)
        k = int(np.argmax(err))
        if not np.isfinite(err[k]) or err[k] > worst.ratio:
            worst = Mismatch(float(err[k]), c, float(t_ref[k]))
    return worst
