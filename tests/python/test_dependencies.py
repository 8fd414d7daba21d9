"""The declared `dependencies` against the finite-difference sparsity of the FMUs (issue 24).

The declarations (ModelStructure) say which knowns each unknown depends on; without them
OMSimulator reported a 13-signal algebraic loop at initialization
(tests/python/test_omsimulator.py::test_ssps_load_as_shipped). Here they are compared with what
the FMUs do, measured independently of them:

* InitialUnknowns: every known (each parameter and each Real input) is changed in its own fresh
  instance before ExitInitializationMode (a Real by 1e-6 of its size, an Integer or Boolean to
  another allowed value) and every scalar Real InitialUnknown is read after it;
* Outputs and Derivatives (the plant, Model Exchange, Continuous-Time Mode): every state and input
  changed by central differences, at two points.

A known that moves an unknown by more than 1e-12 of the unknown's size (max(|y|, 1)) and is not
declared fails: round-off stays below 1e-15. A declared known that moves nothing at all, at any
of the FMU's points (POINTS), fails too. The plant's lists are written from its start equations
(build_deps.rs derives its outputs' through them); the exception is `gamma` and `der(h)` on the
trim's parameters: they read alpha and theta, whose difference at every start is dtheta0 - dalpha0
(the trim is level), so the trim's parameters reach them at round-off only. The controllers', the
Command's and the Actuators' lists are written by hand in modelDescription/ (the outputs on the
output limits, which the points with a limit active show); the LQI's outputs may list its grid
maxima and output limits unmoved (LQI_SILENT), and an array element what moves another element (allowed_silent).
What is left without a list (the Command's shaped_end, the LQI's flyable_points and
closed_loop_max_re) reads every parameter and is checked in the missing direction only.
test_declared_dependencies_can_fail shows both directions catch a wrong declaration.
test_fmi3.py::test_declared_output_dependencies checks every FMU's Outputs in Model Exchange.
"""
import ctypes
import functools
import re

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from waverider import fmu as fmu_loop  # noqa: E402

PLANT = "HypersonicVehicle"
FMUS = [PLANT, "LqrRigid", "LqrFlexible", "LqiScheduled", "Command", "Actuators"]
REAL = ("Real", "Float64")
CLEAR = 1e-12  # a change above this, relative to max(|y|, 1), is a dependency
# The plant's perturbed start (the second point): every state off its trim.
PERTURBED = {"dv0": 5.0, "dalpha0": 0.005, "dq0": 0.01, "dh0": 10.0, "dtheta0": 0.01}


def path_of(name, standard):
    return str((fmu_loop.DIST / "fmi3" if standard == 3 else fmu_loop.DIST) / f"{name}.fmu")


@functools.cache
def description(name, standard):
    path = path_of(name, standard)
    return read_model_description(path), extract(path)


def instance(name, standard, interface, k):
    md, unzipped = description(name, standard)
    cls = {("cs", 2): FMU2Slave, ("cs", 3): FMU3Slave, ("me", 2): FMU2Model, ("me", 3): FMU3Model}[interface, standard]
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
              instanceName=f"deps{standard}{interface}-{name}-{k}")
    fmu.instantiate()
    return fmu


def set_value(fmu, standard, var, value):
    if standard == 2:
        f = {"Real": fmu.setReal, "Integer": fmu.setInteger, "Enumeration": fmu.setInteger, "Boolean": fmu.setBoolean}
    else:
        f = {"Float64": fmu.setFloat64, "Int32": fmu.setInt32, "Enumeration": fmu.setInt64, "Boolean": fmu.setBoolean}
    f[var.type]([var.valueReference], [value])


def start_of(var):
    if var.type in REAL:
        return float(var.start) if var.start is not None else 0.0
    if var.type == "Boolean":
        return str(var.start).lower() in ("true", "1")
    return int(var.start)


def changed(var, md, base):
    """Another value of `var` than its value at the point (`base`, else its start): a Real moved by
    1e-6 of its size (m_modal, 0 = "equal to m", to 1.01 m), an Integer to its neighbour inside
    [min, max], a Boolean flipped."""
    s = base.get(var.name, start_of(var))
    if var.type in REAL:
        if var.name == "m_modal" and s == 0.0:
            return 1.01 * start_of(next(v for v in md.modelVariables if v.name == "m"))
        return s + 1e-6 * max(abs(s), 1.0)
    if var.type == "Boolean":
        return not s
    if var.type == "Enumeration":
        values = sorted(int(i.value) for i in var.declaredType.items)
        return next(v for v in values if v != s)
    hi = int(var.max) if var.max is not None else s + 1
    return s + 1 if s + 1 <= hi else s - 1


def knowns_of(md):
    """The knowns at initialization: the scalar parameters and Real inputs (not Strings)."""
    return [v for v in md.modelVariables if not v.dimensions and (
        (v.causality == "parameter" and v.type != "String") or (v.causality == "input" and v.type in REAL))]


def initial_unknowns(md):
    """The scalar Real InitialUnknowns (fmpy reads an FMI 3.0 array, K or x_trim, only with its length)."""
    return [u for u in md.initialUnknowns if u.variable.type in REAL and not u.variable.dimensions]


@functools.cache
def plant_trim():
    """The plant's start state (its trim at Ma 8 / 26 km) by name: the controllers' state inputs
    are set there (their start values, 0 for the states, saturate the regulators' outputs)."""
    md, _ = description(PLANT, 2)
    fmu = instance(PLANT, 2, "cs", 0)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    x = dict(zip(fmu_loop.STATES, fmu.getReal([vr[n] for n in fmu_loop.STATES])))
    fmu.freeInstance()
    return x


# The points at which the InitialUnknowns are measured, per FMU: the plant at its default and its
# perturbed start; the regulators at their inputs at the plant's trim and 1 % and 1e-3 off it, then
# off it both ways with output limits 1e-4 either side of its outputs at the trim, so that each output sits
# at a limit (its upper one at one point, its lower at the other), where the limits move it;
# the Actuators at their default commands and with delta_e_cmd 0.1 rad beyond each servo limit.
# The LQI is measured on a 3 x 3 grid around Ma 8 / 26 km (LQI_GRID; its default has 5 x 7 points):
# every instance designs its whole schedule, and the smaller grid makes the measurement 4 times cheaper.
LQI_GRID = {"mach_min": 7.5, "mach_max": 8.5, "mach_step": 0.5, "altitude_min": 25000.0, "altitude_max": 27000.0,
            "altitude_step": 1000.0}
POINTS = {PLANT: 2, "LqrRigid": 4, "LqrFlexible": 4, "LqiScheduled": 2, "Command": 1, "Actuators": 3}


@functools.cache
def narrow_limits(name):
    """Output limits 1e-4 either side of the regulator's outputs at the plant's trim (Model Exchange:
    u* + K (x - x*), not u* where its design's trim is not the plant's, as LqrRigid's)."""
    md, _ = description(name, 2)
    by_name = {v.name: v for v in md.modelVariables}
    fmu = instance(name, 2, "me", 999)
    fmu.setupExperiment(startTime=0.0)
    for n, v in base_point(name, 2, 0).items():
        set_value(fmu, 2, by_name[n], v)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    phi, delta_e = fmu.getReal([by_name["phi"].valueReference, by_name["delta_e"].valueReference])
    fmu.freeInstance()
    return {"phi_min": phi - 1e-4, "phi_max": phi + 1e-4, "delta_e_min": delta_e - 1e-4, "delta_e_max": delta_e + 1e-4}


def base_point(name, standard, point):
    """{variable: value} set in Initialization Mode at the measurement point `point` (POINTS)."""
    md, _ = description(name, standard)
    if name == PLANT:
        return {v.name: PERTURBED[v.name] for v in md.modelVariables if point and v.name in PERTURBED}
    if name == "Actuators":
        limit = {v.name: start_of(v) for v in md.modelVariables if v.name.startswith("servo_limit_")}
        return [{}, {"delta_e_cmd": limit["servo_limit_max"] + 0.1}, {"delta_e_cmd": limit["servo_limit_min"] - 0.1}][point]
    trim = plant_trim()
    sign = [0.0, 1.0, 1.0, -1.0][point]
    inputs = {v.name: trim[v.name] * (1.0 + 0.01 * sign) + 1e-3 * sign
              for v in md.modelVariables if v.causality == "input" and v.name in trim}
    grid = LQI_GRID if name == "LqiScheduled" else {}
    return {**inputs, **grid, **(narrow_limits(name) if point >= 2 else {})}


@functools.cache
def initial_sparsity(name, standard, interface, point):
    """{unknown: {known: |change| / max(|y|, 1)}} after ExitInitializationMode, each known
    changed alone in a fresh instance, at the measurement point `point` (base_point)."""
    md, _ = description(name, standard)
    by_name = {v.name: v for v in md.modelVariables}
    unknowns = initial_unknowns(md)
    base = base_point(name, standard, point)

    def initialized(values, k):
        fmu = instance(name, standard, interface, k)
        if standard == 2:
            fmu.setupExperiment(startTime=0.0)
            for n, v in values.items():
                set_value(fmu, 2, by_name[n], v)
            fmu.enterInitializationMode()
        else:
            for n, v in values.items():
                set_value(fmu, 3, by_name[n], v)
            fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        vrs = [u.variable.valueReference for u in unknowns]
        y = np.array(fmu.getReal(vrs) if standard == 2 else fmu.getFloat64(vrs))
        fmu.freeInstance()
        return y

    y0 = initialized(base, 0)
    assert np.all(np.isfinite(y0)), name
    scale = np.maximum(np.abs(y0), 1.0)
    out = {u.variable.name: {} for u in unknowns}
    for k, var in enumerate(knowns_of(md)):
        try:
            rel = np.abs(initialized({**base, var.name: changed(var, md, base)}, k + 1) - y0) / scale
        except FMICallException as e:
            # A value that no longer exists (LqrFlexible's K[1,10] with modes = 2: a clear error,
            # never a fatal one) moved with the known.
            assert e.status == 3, (name, var.name, e)
            rel = np.full(len(unknowns), np.inf)
        for u, r in zip(unknowns, rel):
            out[u.variable.name][var.name] = float(r)
    return out


def declared(entries):
    """{unknown: the known names its `dependencies` list, or None (all knowns)}."""
    return {u.variable.name: None if u.dependencies is None else {d.name for d in u.dependencies} for u in entries}


def problems(decl, measured, exact, allowed=None):
    """What the declarations get wrong against the measured sparsities (one dict per point): a
    known that clearly moves an unknown and is not declared ("missing"), and where `exact`, a
    declared known that moves it at no point, outside `allowed` ({unknown: knowns}) ("extra")."""
    out = []
    for unknown, deps in decl.items():
        if unknown not in measured[0]:
            continue
        knowns = measured[0][unknown]
        for known in knowns:
            if known == unknown:
                continue  # an output that is itself a state is its own known, not a dependency
            moves = [m[unknown][known] for m in measured]
            listed = deps is None or known in deps
            if not listed and max(moves) > CLEAR:
                out.append(f"missing: {unknown} moves with {known} (by {max(moves):.1e} of its size) but does not list it")
            if exact and deps is not None and known in deps and max(moves) == 0.0 and \
                    known not in (allowed or {}).get(unknown, set()):
                out.append(f"extra: {unknown} lists {known}, which moves it at no point")
    return out


def plant_round_off(decl):
    """`gamma` and `der(h)` may list the trim's parameters without moving: those alpha and theta share."""
    common = decl["alpha"] & decl["theta"]
    return {"gamma": common, "der(h)": common}


# The scheduled LQI's outputs may list these unmoved: its grid maxima (the grid runs from the
# minimum by the step up to the maximum, so a change of 1e-6 of a maximum adds no grid point; a
# larger one, a smaller grid, changes the gains) and its output limits (it initializes only with
# limits that hold the grid's trims, so no point saturates it: the limits' point is the regulators').
LQI_SILENT = {"mach_max", "altitude_max", "phi_min", "phi_max", "delta_e_min", "delta_e_max"}


def allowed_silent(name, decl, measured):
    """{unknown: the declared knowns that may move it at no measured point}: the plant's round-off
    pair; the LQI's outputs on its grid maxima; an array element (K[1,2], x_trim[3]) on what moves
    another element of its array (FMI 3.0 declares the array with one list, the union)."""
    out = plant_round_off(decl) if name == PLANT else {}
    if name == "LqiScheduled":
        out.update({"phi": LQI_SILENT, "delta_e": LQI_SILENT})
    # Left without a list (every parameter), checked in the missing direction only: the Command's
    # shaped_end (0 at the default profile, without a segment), the LQI's closed_loop_max_re (the
    # maximum over the flyable grid points, which its grid and output limits choose).
    for u in {"Command": ["shaped_end"], "LqiScheduled": ["closed_loop_max_re"]}.get(name, []):
        out[u] = decl[u]
    arrays = {}
    for u in decl:
        if u.endswith("]"):
            arrays.setdefault(u.split("[")[0], []).append(u)
    for elements in arrays.values():
        moving = {k for u in elements for m in measured for k, r in m.get(u, {}).items() if r > 0.0}
        for u in elements:
            out[u] = out.get(u, set()) | moving
    return out


def test_plant_declares_the_dependencies_of_its_start_equations():
    """The hand-written lists (modelDescription/HypersonicVehicle.xml) say what the start equations
    read, in names, and build_deps.rs composes the outputs' from them (independent facts here)."""
    md, _ = description(PLANT, 2)
    decl = declared(md.initialUnknowns)
    vehicle = {v.name for v in md.modelVariables if v.causality == "parameter"} - {
        "zeta", "mach0", "h0", "trim_start", "dv0", "dalpha0", "dq0", "dh0", "dtheta0", "tolerance", "max_steps"}
    trim = vehicle | {"mach0", "h0"}
    assert decl["v"] == {"mach0", "h0", "dv0"} and decl["h"] == {"h0", "dh0"} and decl["q"] == {"dq0"}
    assert decl["eta1_dot"] == decl["eta2_dot"] == decl["eta3_dot"] == set()
    assert decl["alpha"] == trim | {"trim_start", "dalpha0"} and decl["theta"] == trim | {"trim_start", "dtheta0"}
    assert decl["eta1"] == trim | {"trim_start"} and decl["v_trim"] == {"mach0", "h0"} and decl["alpha_trim"] == trim
    assert decl["mach"] == {"mach0", "h0", "dv0", "dh0"} and decl["der(theta)"] == {"dq0"} and decl["der(eta1)"] == set()
    assert decl["thrust"] == trim | {"trim_start", "dv0", "dalpha0", "dh0", "phi"}
    assert decl["lift"] == decl["thrust"] | {"delta_e"}
    # No parameter is declared for what it cannot change at initialization.
    assert not [u for u, d in decl.items() if d is None or d & {"tolerance", "max_steps", "zeta"}]


@pytest.mark.parametrize("name,standard", [(n, 2) for n in FMUS] + [(PLANT, 3)])
def test_declared_initial_dependencies(name, standard):
    """The InitialUnknowns against their finite-difference sparsity (Co-Simulation; for the
    controllers Model Exchange, where their outputs see their inputs), at the POINTS of each FMU:
    no dependency missing, and none declared that moves nothing at any point (allowed_silent
    names the exceptions). Every FMU in FMI 2.0, the plant in FMI 3.0 too: the other FMI 3.0
    descriptions are rendered from the FMI 2.0 ones, and test_fmi3_dependencies_are_the_fmi2_ones
    checks that their lists are the FMI 2.0 ones by name, so the FMI 2.0 measurement covers them
    (test_fmi3.py::test_declared_output_dependencies measures their Outputs in FMI 3.0)."""
    md, _ = description(name, standard)
    decl = declared(initial_unknowns(md))
    # The controllers in Model Exchange, where their outputs see their inputs; the Actuators in
    # Co-Simulation, the only interface with an input_delay.
    interface = "me" if name.startswith(("Lqr", "Lqi")) else "cs"
    measured = [initial_sparsity(name, standard, interface, p) for p in range(POINTS[name])]
    found = problems(decl, measured, True, allowed_silent(name, decl, measured))
    assert not found, f"{name} FMI {standard}.0:\n" + "\n".join(found)
    # Not trivially empty: some declared known moves some unknown clearly.
    assert any(r > CLEAR for point in measured for m in point.values() for r in m.values()), name


def listed(md, section):
    """{variable: the names its `dependencies` list} of one ModelStructure section, an FMI 2.0 array
    element under its array's name (K[1,2] as K, as FMI 3.0 declares it) with the union of its
    elements' lists; no list is written out as what FMI 2.0.5 §2.2.8 says it means, every known:
    the inputs and states (Outputs, Derivatives), also the parameters (InitialUnknowns)."""
    def base(name):
        return re.sub(r"\[[0-9,]*\]$", "", name)

    states = {base(d.variable.derivative.name) for d in md.derivatives}
    knowns = {base(v.name) for v in md.modelVariables if v.causality == "input"} | states
    if section == "initialUnknowns":
        knowns |= {base(v.name) for v in md.modelVariables if v.causality == "parameter"}
    out = {}
    for u in getattr(md, section):
        deps = knowns if u.dependencies is None else {base(d.name) for d in u.dependencies}
        out.setdefault(base(u.variable.name), set()).update(deps)
    return out


@pytest.mark.parametrize("name", FMUS)
def test_fmi3_dependencies_are_the_fmi2_ones(name):
    """The FMI 3.0 description's Outputs, ContinuousStateDerivatives and InitialUnknowns list, by
    name, what the FMI 2.0 one lists (build_fmi3.rs renders the one from the other), so the FMI 2.0
    measurements of this file cover the FMI 3.0 FMUs' parameters. The one difference is the
    Command's outputs, which list time in FMI 3.0 (FMI 2.0 cannot name it: test_fmi3.py)."""
    md2, md3 = description(name, 2)[0], description(name, 3)[0]
    for section in ["outputs", "derivatives", "initialUnknowns"]:
        fmi2, fmi3 = listed(md2, section), listed(md3, section)
        if name == "Command" and section == "outputs":
            fmi2 = {k: d | {"time"} for k, d in fmi2.items()}
        assert fmi3 == fmi2, (name, section, {k: (fmi2.get(k), fmi3.get(k)) for k in fmi2.keys() | fmi3.keys()
                                              if fmi2.get(k) != fmi3.get(k)})
    # Not vacuous: the FMI 3.0 lists are specific (not every known), as measured in FMI 2.0 above.
    if name == PLANT:
        fmi3 = listed(md3, "initialUnknowns")
        assert fmi3["v"] == {"mach0", "h0", "dv0"} and "delta_e" in fmi3["lift"] - fmi3["thrust"]
        assert listed(md3, "outputs")["thrust"] == {"v", "alpha", "h", "eta1", "eta2", "eta3", "phi"}


@functools.cache
def plant_output_sparsity(standard, point):
    """{output or derivative: {state or input: |central difference| / max(|y|, 1)}}, the plant in
    Continuous-Time Mode at its trim (point 0) or 1e-3..1 % off it with other inputs (point 1)."""
    md, _ = description(PLANT, standard)
    fmu = instance(PLANT, standard, "me", 100 + point)
    if standard == 2:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    else:
        fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    get = fmu.getReal if standard == 2 else fmu.getFloat64
    set_ = fmu.setReal if standard == 2 else fmu.setFloat64
    states = [d.variable.derivative for d in md.derivatives]
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    unknowns = [u.variable for u in md.outputs if u.variable.type in REAL] + [d.variable for d in md.derivatives]
    x0 = np.array(get([s.valueReference for s in states]))
    u0 = np.array(get([v.valueReference for v in inputs]))
    if point:
        x0 = x0 + np.array([5, 0.005, 0.01, 3, 0.004, 0.01, 0.02, 0.005, 0.01, 0.002, 0.005])
        u0 = u0 * 1.05

    def y(x, u):
        fmu.setContinuousStates((ctypes.c_double * len(x))(*x), len(x))
        set_([v.valueReference for v in inputs], list(u))
        return np.array(get([v.valueReference for v in unknowns]))

    scale = np.maximum(np.abs(y(x0, u0)), 1.0)
    out = {v.name: {} for v in unknowns}
    for j, var in enumerate(states + inputs):
        x, u = x0.copy(), u0.copy()
        vec, k = (x, j) if j < len(states) else (u, j - len(states))
        h = 1e-6 * max(abs(vec[k]), 1e-2)
        vec[k] += h
        yp = y(x, u)
        vec[k] -= 2 * h
        ym = y(x, u)
        for v, r in zip(unknowns, np.abs(yp - ym) / scale):
            out[v.name][var.name] = float(r)
    fmu.freeInstance()
    return out


@pytest.mark.parametrize("standard", [2, 3])
def test_plant_outputs_and_derivatives_are_their_sparsity(standard):
    """Each Output's and Derivative's declared states and inputs are exactly those that move it
    (Model Exchange, two points): the forces read v, alpha, h and the eta (not q, theta or the
    eta_dot), thrust phi but not delta_e; der(h) = v sin(theta - alpha); der(theta) = q."""
    md, _ = description(PLANT, standard)
    decl = declared([u for u in md.outputs if u.variable.type in REAL] + list(md.derivatives))
    measured = [plant_output_sparsity(standard, p) for p in (0, 1)]
    found = problems(decl, measured, exact=True)
    assert not found, f"FMI {standard}.0:\n" + "\n".join(found)
    assert decl["thrust"] == {"v", "alpha", "h", "eta1", "eta2", "eta3", "phi"}
    assert decl["der(h)"] == {"v", "alpha", "theta"} and decl["der(theta)"] == {"q"}


def test_declared_dependencies_can_fail():
    """Negative controls: the plant's parsed declarations made wrong in each direction are caught,
    by the comparison the tests above use on the same measurements."""
    md, _ = description(PLANT, 2)
    decl = declared(initial_unknowns(md))
    measured = [initial_sparsity(PLANT, 2, "cs", p) for p in (0, 1)]
    allowed = plant_round_off(decl)
    assert problems(decl, measured, True, allowed) == []
    wrong = {**decl, "thrust": decl["thrust"] - {"phi"}}
    assert problems(wrong, measured, True, allowed) == [
        "missing: thrust moves with phi (by %.1e of its size) but does not list it" % max(m["thrust"]["phi"] for m in measured)]
    wrong = {**decl, "v": decl["v"] | {"zeta"}}
    assert problems(wrong, measured, True, allowed) == ["extra: v lists zeta, which moves it at no point"]
    # The earlier rule (every parameter for every InitialUnknown) is refused as over-declared.
    every = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert any(p.startswith("extra: v lists") for p in problems({**decl, "v": every}, measured, True, allowed))
    # The Actuators: delta_e without the servo limit its saturated point shows, phi on servo_omega.
    md_a, _ = description("Actuators", 2)
    decl_a = declared(initial_unknowns(md_a))
    act = [initial_sparsity("Actuators", 2, "cs", p) for p in range(POINTS["Actuators"])]
    assert problems(decl_a, act, True) == []
    assert [p.split(" (")[0] for p in problems({**decl_a, "delta_e": decl_a["delta_e"] - {"servo_limit_max"}}, act, True)] == [
        "missing: delta_e moves with servo_limit_max"]
    assert problems({**decl_a, "phi": decl_a["phi"] | {"servo_omega"}}, act, True) == [
        "extra: phi lists servo_omega, which moves it at no point"]
    # Outputs: lift said to depend on q, der(alpha) said not to.
    outputs = declared([u for u in md.outputs if u.variable.type in REAL] + list(md.derivatives))
    me = [plant_output_sparsity(2, p) for p in (0, 1)]
    assert problems({**outputs, "lift": outputs["lift"] | {"q"}}, me, True) == ["extra: lift lists q, which moves it at no point"]
    assert [p.split(" (")[0] for p in problems({**outputs, "der(alpha)": outputs["der(alpha)"] - {"q"}}, me, True)] == [
        "missing: der(alpha) moves with q"]
