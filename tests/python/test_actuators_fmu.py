"""The `Actuators` FMU (issue 26) through fmpy (FMI 2.0 and 3.0, Co-Simulation and Model Exchange)
and its closed loop dist/ssp/closed-loop-lqr-flexible-actuated.ssp (and OSP) in libcosim and in
fmpy's SSP runner. Needs `make fmus`.

* Co-Simulation: a step of the commands, delayed by input_delay = 2.4 steps, against the servo's
  and the valve's analytic step responses (omega^2 / (s^2 + 2 zeta omega s + omega^2), 1 / (1 + tau s)),
  the rate limit raised so the servo stays linear: an independent reference.
* Model Exchange: fmpy's CVode on the same step without the delay (ME refuses a delay), FMI 2.0
  and 3.0.
* The loop in libcosim equals the native loop with the same actuators and libcosim's convention
  (`waverider simulate --ordering jacobi --first-input trim --actuator ...`), as test_cosim.py
  does for the loop without actuators; fmpy's SSP runner (without and with a 12 ms input delay)
  equals `--first-input zero`; the three FMI 3.0 FMUs in a Jacobi loop on fmpy's FMU3Slave (12 ms
  delay) equal `--first-input trim`.
"""
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ROOT
from test_cosim import DIST, NS, H, flex_trim, libcosim_run, native, verdict, bindings
from waverider import fmu as fmu_loop

U0 = (0.29133893595384003, 0.573798472756015)  # the design trim input, the inputs' start values
DPHI, DDE = 0.02, 0.01
T_STEP = 0.1
OMEGA, ZETA, TAU_V = 50.0, 0.7, 0.05


def analytic(t):
    wd = OMEGA * np.sqrt(1 - ZETA**2)
    s = np.where(t > 0, 1 - np.exp(-ZETA * OMEGA * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2) * np.sin(wd * t)), 0.0)
    v = np.where(t > 0, 1 - np.exp(-np.maximum(t, 0) / TAU_V), 0.0)
    return U0[0] + DPHI * v, U0[1] + DDE * s


def step_input():
    dt = np.dtype([("time", np.float64), ("phi_cmd", np.float64), ("delta_e_cmd", np.float64)])
    return np.array([(0.0, *U0), (T_STEP, *U0), (T_STEP, U0[0] + DPHI, U0[1] + DDE), (2.0, U0[0] + DPHI, U0[1] + DDE)], dtype=dt)


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
def test_fmu_validates_and_its_cs_step_response_is_analytic(fmi3):
    path = DIST / ("fmi3" if fmi3 else "") / "Actuators.fmu"
    assert validate_fmu(str(path)) == []
    tau = 2.4 * H
    r = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=0.5, step_size=H, output_interval=H,
                     input=step_input(), start_values={"input_delay": tau, "servo_rate_limit": 100.0},
                     output=["phi", "delta_e", "phi_act", "delta_e_act"])
    phi, de = analytic(r["time"] - T_STEP - tau)
    assert np.max(np.abs(r["delta_e"] - de)) < 1e-7 * DDE * 100, np.max(np.abs(r["delta_e"] - de))
    assert np.max(np.abs(r["phi"] - phi)) < 1e-7 * DPHI * 100, np.max(np.abs(r["phi"] - phi))
    assert np.array_equal(r["phi"], r["phi_act"])


UNITS = {"servo_omega": "rad/s", "servo_zeta": None, "servo_rate_limit": "rad/s", "servo_limit_min": "rad",
         "servo_limit_max": "rad", "valve_tau": "s", "input_delay": "s"}  # DESIGN.md "Actuators and delay"


def test_parameter_attributes_are_the_library_ranges():
    """The Actuators' min/max/start in modelDescription.xml (FMI 2.0 and 3.0, as fmpy reads them) are
    the library's ACTUATOR_RANGES and defaults (waverider.DEFAULTS, from settings::ranges), and their
    units DESIGN.md's (servo_omega in rad/s). FMI's min is inclusive: where the library excludes the
    lower end (servo_omega, servo_zeta, servo_rate_limit > 0) the FMU refuses min itself when set."""
    import waverider
    from fmpy import read_model_description
    ranges, defaults = waverider.DEFAULTS["actuator_ranges"], waverider.DEFAULTS["actuators"]
    assert list(ranges) == list(UNITS)
    for path in [DIST / "Actuators.fmu", DIST / "fmi3" / "Actuators.fmu"]:
        md = read_model_description(str(path))
        v = {x.name: x for x in md.modelVariables}
        for name, (lo, hi, open_below) in ranges.items():
            x = v[name]
            assert (float(x.min), float(x.max), float(x.start)) == (lo, hi, defaults[name]), (path, name)
            assert x.unit == UNITS[name] and x.causality == "parameter", (path, name, x.unit)
            assert open_below == (name in ("servo_omega", "servo_zeta", "servo_rate_limit"))
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        simulate_fmu(str(DIST / "Actuators.fmu"), stop_time=0.01, start_values={"servo_omega": 0.0})


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
def test_model_exchange_flies_the_same_equations(fmi3):
    path = DIST / ("fmi3" if fmi3 else "") / "Actuators.fmu"
    r = simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=0.5, output_interval=H, input=step_input(),
                     start_values={"servo_rate_limit": 100.0}, relative_tolerance=1e-10, output=["phi", "delta_e"])
    phi, de = analytic(r["time"] - T_STEP)
    assert np.max(np.abs(r["delta_e"] - de)) < 1e-6 * DDE * 100
    assert np.max(np.abs(r["phi"] - phi)) < 1e-6 * DPHI * 100


@pytest.mark.parametrize("fmi3", [False, True], ids=["fmi2", "fmi3"])
def test_model_exchange_refuses_a_delay_with_fmi_error_and_the_reason(fmi3):
    """ExitInitializationMode answers fmi2Error / fmi3Error (status 3 in both) and the log line says
    what was wrong (the value), what is allowed (0 for Model Exchange) and why (FMI.md: an error
    names the expected value)."""
    from fmpy.fmi1 import FMICallException
    from test_fmi3 import Plant3
    reason = ("input_delay = 0.01 is not allowed: expected 0 for Model Exchange: a transport delay is not an ODE "
              "(it has no finite state); margins takes it exactly, simulate and the Actuators FMU in Co-Simulation "
              "fly it")
    if fmi3:
        a = Plant3("a3", model_exchange=True, path=str(DIST / "fmi3" / "Actuators.fmu"))
        with pytest.raises(FMICallException) as e:
            a.init(input_delay=0.01)
        assert e.value.status == 3 and str(e.value).startswith("fmi3ExitInitializationMode failed with status 3")
        assert (3, f"fmi3ExitInitializationMode: {reason}") in a.lines, a.lines
        return
    fmu_loop.LOG.lines.clear()
    with pytest.raises(FMICallException) as e:
        simulate_fmu(str(DIST / "Actuators.fmu"), fmi_type="ModelExchange", stop_time=0.1,
                     start_values={"input_delay": 0.01})
    assert e.value.status == 3 and str(e.value).startswith("fmi2ExitInitializationMode failed with status 3")
    assert fmu_loop.LOG.messages("Actuators", status=3) == [f"fmi2ExitInitializationMode: {reason}"]


ACT_SSP = DIST / "ssp" / "closed-loop-lqr-flexible-actuated.ssp"


@pytest.mark.parametrize("source", ["ssp", "osp"])
def test_libcosim_actuated_loop_equals_the_native_loop(tmp_path, waverider, source):
    from libcosimpy.CosimExecution import CosimExecution
    if source == "ssp":
        factory = lambda: CosimExecution.from_ssp_file(str(ACT_SSP), step_size=NS)  # noqa: E731
    else:
        factory = lambda: CosimExecution.from_osp_config_file(str(DIST / "osp" / "closed-loop-lqr-flexible-actuated"))  # noqa: E731
    ok, end, t, x = libcosim_run(factory)
    assert ok and end == 30_000_000_000
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input",
                 "trim", "--actuator", "input_delay=0")
    err = np.max(np.abs(x - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"libcosim ({source}) with actuators vs native: max |dx|/s = {err:.2e}")
    assert err <= 1e-8, err
    assert verdict(t, x, flex_trim(waverider)) == "converged"


# Bounds of fmpy's SSP runner against the native loop, per input delay: without a delay the two fly
# the same plant integrator and actuator code on the same inputs (measured 0.0 of the scale, the
# last bit); with 12 ms (2.4 steps: the delay line's fractional part) measured 2.0e-10.
SSP_DELAY_BOUND = {0.0: 1e-12, 0.012: 1e-8}


@pytest.mark.parametrize("delay", sorted(SSP_DELAY_BOUND))
def test_fmpy_ssp_runner_actuated_loop_equals_the_native_loop(tmp_path, delay):
    """fmpy's SSP runner starts every connector at 0.0 (test_cosim.py) and sets no input before
    ExitInitializationMode: the Actuators start at rest at their start values (the design trim
    input), their first command and the plant's first input are 0, and the controller's first step
    reads x = 0 (its output: its limits). `waverider simulate --ordering jacobi --first-input zero
    --actuator ...` is that convention natively (docs/actuators.md), also with an input delay
    (actuators.input_delay bound in the parameter set). 10 s (the loop settles within them; the
    bound per delay: SSP_DELAY_BOUND; the container FMU's bound is 1e-15 for the same reason as the
    first; any wrong start, first input or ordering differs by 1e-2 or more, asserted below
    against libcosim's convention)."""
    from fmpy.ssp.simulation import simulate_ssp
    params = bindings(ACT_SSP)
    bound = [p for p in params.parameters if p.name == "actuators.input_delay"]
    if bound:
        bound[0].value = str(delay)
    else:
        from fmpy.ssp.ssd import Parameter
        params.parameters.append(Parameter(name="actuators.input_delay", type="Real", value=str(delay)))
    r = simulate_ssp(str(ACT_SSP), stop_time=10.0, step_size=H, parameter_set=params)
    x = np.column_stack([r[f"plant.{n}"] for n in fmu_loop.STATES])
    # fmpy's runner steps and appends a row while its time, accumulated as time += H from 0, is below
    # the stop time: in floating point 0.005 summed 2000 times is 10.000000000000163, not below 10,
    # so exactly 2000 rows, the last stamped ~9.995 whose next time is >= 10 (the 30 s loop's 6000
    # sums end below 30, hence its 6001 rows: test_cosim.py).
    assert len(r) == 2000, len(r)
    assert abs(r["time"][-1] - (10.0 - H)) < 1e-9 and r["time"][-1] + H >= 10.0
    args = ("--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--duration", "10",
            "--actuator", f"input_delay={delay}")
    ref = native(tmp_path, *args, "--first-input", "zero")
    # Row k of fmpy holds the state after step k: the native row k + 1.
    err = np.max(np.abs(x[:2000] - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"fmpy SSP runner with actuators (input_delay {delay}) vs native jacobi --first-input zero: "
          f"max |dx|/s = {err:.2e}")
    assert err <= SSP_DELAY_BOUND[delay], err
    other = native(tmp_path, *args, "--first-input", "trim")
    assert np.max(np.abs(x[:2000] - other[1:, 1:12]) / fmu_loop.SCALE) > 1e-2


def test_fmi3_actuated_loop_equals_the_native_loop(tmp_path):
    """The three FMI 3.0 FMUs (plant, LqrFlexible, Actuators with input_delay = 12 ms) in a Jacobi
    loop written here on fmpy's FMU3Slave, libcosim's convention (each instance reads the others'
    outputs of the current point, then all step; the controller's output before its first step is
    u*, the Actuators rest at their start values, the design trim input): `waverider simulate
    --ordering jacobi --first-input trim --actuator input_delay=0.012`, 2 s. The same code on the
    same inputs on both sides: measured equal to the last bit, bound 1e-12 of the per-state scale."""
    from test_fmi3 import Plant3
    delay, duration = 0.012, 2.0
    plant = Plant3("plant", path=str(DIST / "fmi3" / "HypersonicVehicle.fmu")).init(**fmu_loop.nominal_start_values())
    ctrl = Plant3("controller", path=str(DIST / "fmi3" / "LqrFlexible.fmu")).init()
    act = Plant3("actuators", path=str(DIST / "fmi3" / "Actuators.fmu")).init(input_delay=delay)
    get = lambda f, names: list(f.fmu.getFloat64([f.vr[n] for n in names]))  # noqa: E731
    put = lambda f, names, v: f.fmu.setFloat64([f.vr[n] for n in names], v)  # noqa: E731
    rows = []
    n = int(round(duration / H))
    for k in range(n):
        x, u, y = get(plant, fmu_loop.STATES), get(ctrl, ["phi", "delta_e"]), get(act, ["phi", "delta_e"])
        put(ctrl, fmu_loop.STATES, x)
        put(act, ["phi_cmd", "delta_e_cmd"], u)
        put(plant, ["phi", "delta_e"], y)
        for f in (ctrl, act, plant):
            f.fmu.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
        rows.append(get(plant, fmu_loop.STATES))
    for f in (ctrl, act, plant):
        f.fmu.terminate()
        f.fmu.freeInstance()
    ref = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input",
                 "trim", "--duration", str(duration), "--actuator", f"input_delay={delay}")
    err = np.max(np.abs(np.array(rows) - ref[1:, 1:12]) / fmu_loop.SCALE)
    print(f"FMI 3.0 loop with actuators (input_delay {delay}) vs native jacobi --first-input trim: max |dx|/s = {err:.2e}")
    assert err <= 1e-12, err
    # Not trivially equal: the loop moves (the perturbation) by far more than the bound.
    assert np.max(np.abs(ref[-1, 1:12] - ref[0, 1:12]) / fmu_loop.SCALE) > 1e-2
    # And the convention matters: fmpy's runner's (every connector starts at 0: --first-input
    # zero) misses this loop by far more than the bound.
    other = native(tmp_path, "--plant", "flexible", "--controller", "flexible", "--ordering", "jacobi", "--first-input",
                   "zero", "--duration", str(duration), "--actuator", f"input_delay={delay}")
    miss = np.max(np.abs(np.array(rows) - other[1:, 1:12]) / fmu_loop.SCALE)
    print(f"  against --first-input zero: {miss:.2e}")
    assert miss > 1e-3, miss
