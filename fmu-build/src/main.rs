//! `fmu-build`: packages `dist/HypersonicVehicle.fmu`, `dist/LqrRigid.fmu` and
//! `dist/LqrFlexible.fmu` from the one cdylib and the hand-reviewed `modelDescription/*.xml`.
//!
//! Each archive holds `modelDescription.xml` (the file with the InitialUnknowns' dependencies
//! build.rs fills in, `waverider::fmi::generated::*::FMI2_XML`), `binaries/linux64/<modelIdentifier>.so` (the
//! stripped `libwaverider.so`, renamed), `documentation/index.html` (what it is, the variable
//! table with units, a closed-loop or design result table computed with the same library) and
//! `documentation/licenses/`. Forward slashes, deflate, no symlinks.
//!
//! The same FMUs as FMI 3.0 go to `dist/fmi3/<Name>.fmu`: the model description build.rs renders
//! from the same `modelDescription/<Name>.xml` (`waverider::fmi::generated::*::FMI3_XML`),
//! `binaries/x86_64-linux/<modelIdentifier>.so` (the same library, which exports both standards),
//! the same documentation and licenses.
//!
//! It also writes the closed loop's system files: `dist/ssp/closed-loop-lqr-{flexible,rigid}.ssp`
//! (SSP 1.0: SystemStructure.ssd, the FMUs under resources/, parameter bindings in .ssv files;
//! identifier names and OMSimulator's annotations, `ssd.rs`) and
//! `dist/osp/closed-loop-lqr-flexible/OspSystemStructure.xml` with the FMUs beside it (libcosim),
//! and the climb of scenario (b) (issue 12): `dist/ssp/climb-lqi-scheduled.ssp` and
//! `dist/osp/climb-lqi-scheduled/` (Command -> LqiScheduled <-> HypersonicVehicle).
//!
//! Usage: `fmu-build [--lib target/release/libwaverider.so] [--out dist]` from the repository root.

mod actuated;
mod container;
mod ls_ref;
mod parts;
mod ssd;

use parts::{
    Entries, R, attr, connectors, controller_params, esc, plant_params, ssd_head, ssd_tail, write_ssp_archive,
};
use quick_xml::Reader;
use quick_xml::events::Event;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use waverider::analysis::schedule::default_grid;
use waverider::analysis::{Weights, design};
use waverider::model::{INPUT_NAMES, Params, STATE_NAMES, Vehicle};
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH};
use waverider::sim::tracking::TrackingScenario;
use waverider::sim::{Scenario, SimConfig};

const FMUS: [(&str, &str); 6] = [
    ("HypersonicVehicle", "Flexible air-breathing hypersonic vehicle plant (11 states, inputs phi and delta_e)."),
    ("LqrRigid", "LQR controller designed on the rigid (5-state) model."),
    ("LqrFlexible", "LQR controller designed on the flexible (11-state) model."),
    (
        "LqiScheduled",
        "Gain-scheduled LQI tracking controller (integral action on v and h, scheduled on the reference).",
    ),
    ("Command", "Reference generator: a step-and-hold profile of up to 8 segments, rate-limited (v_ref, h_ref)."),
    (
        "Actuators",
        "Actuators between controller and plant: elevator servo with position and rate limits, fuel-valve lag, input delay.",
    ),
];

struct Row {
    name: String,
    vr: String,
    ty: String,
    causality: String,
    variability: String,
    unit: String,
    start: String,
    description: String,
}

fn variables(xml: &str) -> R<Vec<Row>> {
    let mut reader = Reader::from_str(xml);
    let mut rows: Vec<Row> = Vec::new();
    let mut in_variables = false;
    let fmi3 = xml.contains("fmiVersion=\"3.0\"");
    loop {
        match reader.read_event()? {
            Event::Start(e) if e.name().as_ref() == b"ModelVariables" => in_variables = true,
            Event::End(e) if e.name().as_ref() == b"ModelVariables" => in_variables = false,
            Event::Start(e) | Event::Empty(e) if fmi3 && in_variables => {
                if let t @ (b"Float64" | b"Int32" | b"Boolean" | b"Enumeration") = e.name().as_ref() {
                    rows.push(Row {
                        name: attr(&e, "name"),
                        vr: attr(&e, "valueReference"),
                        ty: String::from_utf8_lossy(t).into_owned(),
                        causality: attr(&e, "causality"),
                        variability: attr(&e, "variability"),
                        unit: attr(&e, "unit"),
                        start: attr(&e, "start"),
                        description: attr(&e, "description"),
                    });
                }
            }
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"ScalarVariable" => rows.push(Row {
                    name: attr(&e, "name"),
                    vr: attr(&e, "valueReference"),
                    ty: String::new(),
                    causality: attr(&e, "causality"),
                    variability: attr(&e, "variability"),
                    unit: String::new(),
                    start: String::new(),
                    description: attr(&e, "description"),
                }),
                t @ (b"Real" | b"Integer" | b"Boolean" | b"String") => {
                    if let Some(r) = rows.last_mut()
                        && r.ty.is_empty()
                    {
                        r.ty = String::from_utf8_lossy(t).into_owned();
                        r.unit = attr(&e, "unit");
                        r.start = attr(&e, "start");
                    }
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(rows)
}

/// The closed loops of MODEL.md §13 (h = 5 ms, Gauss-Seidel, 30 s), computed with this library.
fn loop_table() -> R<String> {
    let mut t = String::from("<table><tr><th>plant</th><th>controller</th><th>verdict</th></tr>\n");
    for (flex_plant, flex_ctrl, label_p, label_c) in [
        (false, false, "rigid (modes = 0)", "LqrRigid"),
        (true, false, "flexible", "LqrRigid"),
        (true, true, "flexible", "LqrFlexible"),
    ] {
        let (_, r) = Scenario::nominal(flex_plant, Some(flex_ctrl)).run(&SimConfig::default())?;
        let verdict = match (&r.diverged_at, &r.reason) {
            (Some(at), Some(why)) => format!("diverged at t = {at:.3} s: {why}"),
            _ => format!("{} (e(30 s) = {:.4})", r.verdict.as_str(), r.errors.last().copied().unwrap_or(f64::NAN)),
        };
        writeln!(t, "<tr><td>{label_p}</td><td>{label_c}</td><td>{}</td></tr>", esc(&verdict))?;
    }
    t.push_str("</table>\n");
    Ok(t)
}

fn gain_table(flexible: bool) -> R<String> {
    let v = Vehicle::new(if flexible { Params::default() } else { Params::rigid() })?;
    let l = design(&v, DESIGN_MACH, DESIGN_ALTITUDE, &Weights::default())?;
    let n = l.k.ncols();
    let mut t = String::from("<table><tr><th></th>");
    for name in &STATE_NAMES[..n] {
        write!(t, "<th>{name}</th>")?;
    }
    t.push_str("</tr>\n");
    for (i, row) in INPUT_NAMES.iter().enumerate() {
        write!(t, "<tr><td>K[{}, :] ({row})</td>", i + 1)?;
        for j in 0..n {
            write!(t, "<td>{:.4e}</td>", l.k[(i, j)])?;
        }
        t.push_str("</tr>\n");
    }
    write!(t, "<tr><td>x_trim</td>")?;
    for j in 0..n {
        write!(t, "<td>{:.6}</td>", l.x_trim[j])?;
    }
    writeln!(
        t,
        "</tr></table>\n<p>u_trim = ({:.6}, {:.6}); closed-loop max Re = {:.4}; relative Riccati residual {:.1e}.</p>",
        l.u_trim[0],
        l.u_trim[1],
        l.max_closed_loop_re(),
        l.relative_residual
    )?;
    Ok(t)
}

/// LqiScheduled's table: the flexible design's schedule (`sh`, designed once) and the rigid's.
fn schedule_table(sh: &ls_ref::Shared) -> R<String> {
    let mut t = String::from(
        "<table><tr><th>design model</th><th>grid</th><th>flyable points</th><th>closed-loop max Re [1/s]</th></tr>\n",
    );
    let (machs, alts) = default_grid();
    for (label, s) in [("rigid", &ls_ref::default_design(Params::rigid())?), ("flexible (default)", &sh.schedule)] {
        writeln!(
            t,
            "<tr><td>{label}</td><td>Ma {}..{} x {}..{} m ({} points)</td><td>{}</td><td>{:.4}</td></tr>",
            machs[0],
            machs[machs.len() - 1],
            alts[0],
            alts[alts.len() - 1],
            machs.len() * alts.len(),
            s.flyable_count(),
            s.max_closed_loop_re()
        )?;
    }
    t.push_str("</table>\n");
    Ok(t)
}

fn documentation(id: &str, what: &str, rows: &[Row], results: &str, standard: &str) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{id}</title>\n<style>body{{font-family:sans-serif;max-width:70em}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 6px;font-size:90%}}</style></head><body>\n\
         <h1>{id}</h1>\n<p>{what}</p>\n<p>Part of waverider: the rigid/aeroelastic air-breathing hypersonic vehicle model of \
         Xiao, Zhang &amp; Lu (2015), an SI restatement of the Bolender-Doman model. {standard} Model Exchange and Co-Simulation in one FMU; SI units, angles in rad \
         (display unit deg). State order [v, alpha, q, h, theta, eta1, eta1_dot, eta2, eta2_dot, eta3, eta3_dot]; inputs phi \
         (fuel equivalence ratio) and delta_e (elevator, trailing edge down positive).</p>\n"
    );
    if id == "HypersonicVehicle" {
        h.push_str(
            "<p>At initialization the plant trims at (mach0, h0) and starts there plus the perturbations dv0 .. dtheta0 \
             (trim_start = true). Each DoStep integrates the 11-state equations with the inputs held (Dormand-Prince 5(4), \
             error-controlled against the per-state scale, tolerance parameter; with modes, in Lawson's integrating-factor \
             form about a linearization that starts at the trim and follows the flight, so the bending modes do not limit the step). GetDirectionalDerivative \
             (and, in FMI 3.0, GetAdjointDerivative) gives exact derivatives (forward-mode dual numbers). A step the model cannot complete (a detached \
             shock, a non-finite result) returns Discard with the state unchanged and a log line naming the cause; \
             fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi2GetBooleanStatus(fmi2Terminated) (FMI 2.0: stepFailed, \
             fmi2Terminated true), or fmi3DoStep's lastSuccessfulTime and terminateSimulation (FMI 3.0: false, the instance stays \
             in Step Mode at the same point, so a smaller step may be tried), then answer.</p>\n\
             <h2>Closed loops at Ma 8 / 26 km (dv0 = +10 m/s, dalpha0 = +0.01 rad, h = 5 ms, Gauss-Seidel, 30 s)</h2>\n",
        );
    } else if id == "LqiScheduled" {
        h.push_str(
            "<p>At initialization the controller designs a gain schedule (waverider::analysis::schedule) on its design model \
             (design_model: 1 rigid, 2 flexible) over the grid mach_min:mach_max:mach_step x altitude_min:altitude_max:altitude_step: \
             at each point a trim, a linearization and an LQI gain (states int_v, int_h after the plant states). flyable_points and \
             closed_loop_max_re are calculated parameters. DoStep(t, h) samples the inputs set before the step and makes \
             u = sat(u* + K [x - x_r; int_v; int_h]), (K, x*, u*) interpolated bilinearly at the reference (v_ref / a(h_ref), h_ref), \
             x_r = x* with v, h replaced by v_ref, h_ref; its output after the step; then the integrators advance by h (v - v_ref, h - h_ref), \
             held while an output limit binds and the increment would push it further (conditional integration). Model Exchange: \
             int_v, int_h are continuous states, the outputs follow the inputs. Model Exchange and Co-Simulation are different \
             systems: flown fully continuous (plant + LqiScheduled + Command as Model Exchange, RK45 at rtol 1e-9) the climb of \
             scenario (b) differs from the 5 ms Co-Simulation loop by up to 2.9e-3 of a state's nominal over 20 s (eta1 at 1.25 s; \
             examples/lqi_me_vs_cs.py), since Co-Simulation holds the inputs over each step: expect that, not the tolerance. A non-finite input is refused (Error); a reference \
             v_ref <= 0 (a host whose connections start at 0) is refused with a warning and the step holds outputs and integrators. \
             The inputs start at the flexible design trim at Ma 8 / 26 km: unconnected, the controller holds that trim. It has the \
             inputs and outputs of LqrFlexible plus v_ref, h_ref: swapping is a drop-in change of the controller.</p>\n\
             <h2>Schedule at the defaults</h2>\n",
        );
    } else if id == "Actuators" {
        h.push_str(
            "<p>The actuators of waverider::model::actuators (the code of `waverider simulate --actuator ...`, \
             docs/actuators.md), placed between a controller and the HypersonicVehicle: inputs phi_cmd, delta_e_cmd, outputs phi, \
             delta_e. Servo: the rate-limited second order d(delta_e_act)/dt = delta_e_act_dot, d(delta_e_act_dot)/dt = \
             2 zeta omega (sat_R(omega/(2 zeta) (sat_P(delta_e_cmd) - delta_e_act)) - delta_e_act_dot), the output clipped to \
             [servo_limit_min, servo_limit_max]; valve: d(phi_act)/dt = (phi_cmd - phi_act) / valve_tau; input_delay: the command held \
             at t - input_delay drives them (an exact delay line). Co-Simulation: DoStep(t, h) holds the inputs over the step and the \
             outputs after it are the actuators' at t + h; the actuators start at rest at the first command a step receives. Model \
             Exchange: the same equations, refused with input_delay &gt; 0 (a delay is not an ODE); the states start at rest at the \
             inputs of the end of initialization.</p>\n",
        );
    } else if id == "Command" {
        h.push_str(
            "<p>The reference generator of waverider's tracking loop (waverider::sim::command, the code of `waverider simulate \
             --command`). segments (0 .. 8) segments (time_i, v_i, h_i) are used: from time_i on, the targets are v_i m/s and h_i m; \
             before the first the targets are v0, h0, where the references start at t = 0. Each reference moves toward its target \
             at most at rate_v (m/s2) and rate_h (m/s). Co-Simulation: after DoStep(t, h) the outputs are the references at t + h \
             of the continuous profile whatever the step grid (a step is cut at the segment times inside it), so they equal the \
             Model Exchange outputs at the communication points. In FMI 3.0 v_ref and h_ref depend on time (999). Model Exchange: no states; the outputs are the exact rate-limited references at \
             the time of the last SetTime (continuous, with kinks at the segment times). Values are checked when set; the order of \
             the used segments' times at ExitInitializationMode.</p>\n",
        );
    } else {
        h.push_str(
            "<p>At initialization the controller trims and linearizes its design model at (mach0, h0) and solves the CARE; \
             K, x_trim and u_trim are calculated parameters. DoStep(t, h) samples the inputs set before the step and makes \
             u = u* + K (x - x*), limited, its output after the step; before the first step the outputs are u*. LqrRigid and \
             LqrFlexible have the same inputs and outputs: swapping one for the other is a drop-in change.</p>\n\
             <h2>Design at the defaults (Ma 8, 26 km)</h2>\n",
        );
    }
    h.push_str(results);
    h.push_str("<h2>Variables</h2>\n<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n");
    for r in rows {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&r.name),
            r.vr,
            r.ty,
            r.causality,
            r.variability,
            esc(&r.unit),
            esc(&r.start),
            esc(&r.description)
        );
    }
    h.push_str(
        "</table>\n<p>Reference experiments, parameter sets and results (FMI-LS-REF): \
         <a href=\"fmi-ls-ref.html\">fmi-ls-ref.html</a>.</p>\n<p>Licence: MIT OR Apache-2.0, see licenses/.</p>\n</body></html>\n",
    );
    h
}

/// The FMI 3.0 model description of `id`, rendered by build.rs from `modelDescription/<id>.xml`.
fn fmi3_xml(id: &str) -> &'static str {
    use waverider::fmi::generated::*;
    match id {
        "HypersonicVehicle" => hypersonic_vehicle::FMI3_XML,
        "LqrRigid" => lqr_rigid::FMI3_XML,
        "LqiScheduled" => lqi_scheduled::FMI3_XML,
        "Command" => command::FMI3_XML,
        "Actuators" => actuators::FMI3_XML,
        "LqrFlexible" => lqr_flexible::FMI3_XML,
        other => panic!("no FMI 3.0 description for {other}"),
    }
}

/// The FMI 2.0 model description of `id` as the FMU carries it: `modelDescription/<id>.xml` with
/// the InitialUnknowns' dependencies build.rs fills in (build_deps.rs).
fn fmi2_xml(id: &str) -> &'static str {
    use waverider::fmi::generated::*;
    match id {
        "HypersonicVehicle" => hypersonic_vehicle::FMI2_XML,
        "LqrRigid" => lqr_rigid::FMI2_XML,
        "LqiScheduled" => lqi_scheduled::FMI2_XML,
        "Command" => command::FMI2_XML,
        "Actuators" => actuators::FMI2_XML,
        "LqrFlexible" => lqr_flexible::FMI2_XML,
        other => panic!("no FMI 2.0 description for {other}"),
    }
}

/// `fmi3`: the FMI 3.0 package (`out/fmi3/<id>.fmu`) instead of the FMI 2.0 one.
fn package(id: &str, what: &str, lib: &Path, out: &Path, results: &str, fmi3: bool, sh: &ls_ref::Shared) -> R<PathBuf> {
    let (xml, platform, standard, out) = if fmi3 {
        (fmi3_xml(id).to_string(), "x86_64-linux", "FMI 3.0", out.join("fmi3"))
    } else {
        (fmi2_xml(id).to_string(), "linux64", "FMI 2.0", out.to_path_buf())
    };
    std::fs::create_dir_all(&out)?;
    let rows = variables(&xml)?;
    let so = std::fs::read(lib).map_err(|e| format!("{}: {e} (build it with cargo build --release)", lib.display()))?;
    let path = out.join(format!("{id}.fmu"));
    let file = std::fs::File::create(&path)?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    z.start_file("modelDescription.xml", opts)?;
    z.write_all(xml.as_bytes())?;
    z.start_file(format!("binaries/{platform}/{id}.so"), opts.unix_permissions(0o755))?;
    z.write_all(&so)?;
    z.start_file("documentation/index.html", opts)?;
    z.write_all(documentation(id, what, &rows, results, standard).as_bytes())?;
    z.start_file("documentation/licenses/LICENSE.txt", opts)?;
    z.write_all(include_bytes!("../../LICENSE"))?;
    for (name, bytes) in ls_ref::files(id, &xml, fmi3, sh)? {
        z.start_file(name, opts)?;
        z.write_all(&bytes)?;
    }
    z.finish()?;
    Ok(path)
}

/// SSP 1.0 archive: SystemStructure.ssd, the two FMUs under resources/ and one .ssv per component.
fn write_ssp(out: &Path, name: &str, controller: &str) -> R<PathBuf> {
    let id = ssd::ident(name)?;
    let mut ssd = format!(
        "{}<ssd:System name=\"{id}\" description=\"HypersonicVehicle (flexible, Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad) in closed loop with {controller}\">\n    <ssd:Elements>\n",
        ssd_head(&id)
    );
    for (inst, fmu, outs, ins, ssv_name) in [
        ("plant", "HypersonicVehicle", &STATE_NAMES[..], &INPUT_NAMES[..], "plant.ssv"),
        ("controller", controller, &INPUT_NAMES[..], &STATE_NAMES[..], "controller.ssv"),
    ] {
        let _ = write!(
            ssd,
            "      <ssd:Component name=\"{inst}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{fmu}.fmu\">\n{}        \
             <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"resources/{ssv_name}\"/>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n",
            connectors(outs, ins)
        );
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for n in STATE_NAMES {
        let _ = writeln!(
            ssd,
            "      <ssd:Connection startElement=\"plant\" startConnector=\"{n}\" endElement=\"controller\" endConnector=\"{n}\"/>"
        );
    }
    for n in INPUT_NAMES {
        let _ = writeln!(
            ssd,
            "      <ssd:Connection startElement=\"controller\" startConnector=\"{n}\" endElement=\"plant\" endConnector=\"{n}\"/>"
        );
    }
    ssd_tail(&mut ssd, &id, SimConfig::default().duration);
    let (plant, ctrl) = (plant_params(), controller_params());
    let components = [("plant", "HypersonicVehicle", plant.as_slice()), ("controller", controller, ctrl.as_slice())];
    write_ssp_archive(out, name, &ssd, &components, Entries::FmusFirst)
}

/// libcosim's OspSystemStructure.xml with the FMUs beside it.
fn write_osp(out: &Path, name: &str, controller: &str) -> R<PathBuf> {
    let dir = out.join("osp").join(name);
    std::fs::create_dir_all(&dir)?;
    let initial = |params: &[(&str, &str, String)]| {
        let mut x = String::from("            <InitialValues>\n");
        for (n, ty, v) in params {
            let _ = writeln!(x, "                <InitialValue variable=\"{n}\"><{ty} value=\"{v}\"/></InitialValue>");
        }
        x.push_str("            </InitialValues>\n");
        x
    };
    let mut x = format!(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<OspSystemStructure xmlns=\"http://opensimulationplatform.com/MSMI/OSPSystemStructure\" version=\"0.1\">\n    \
         <StartTime>0.0</StartTime>\n    <BaseStepSize>0.005</BaseStepSize>\n    <Algorithm>fixedStep</Algorithm>\n    <Simulators>\n        \
         <Simulator name=\"plant\" source=\"HypersonicVehicle.fmu\">\n{}        </Simulator>\n        \
         <Simulator name=\"controller\" source=\"{controller}.fmu\">\n{}        </Simulator>\n    </Simulators>\n    <Connections>\n",
        initial(&plant_params()),
        initial(&controller_params())
    );
    for (from, to, names) in [("plant", "controller", &STATE_NAMES[..]), ("controller", "plant", &INPUT_NAMES[..])] {
        for n in names {
            let _ = writeln!(
                x,
                "        <VariableConnection>\n            <Variable simulator=\"{from}\" name=\"{n}\"/>\n            <Variable simulator=\"{to}\" name=\"{n}\"/>\n        </VariableConnection>"
            );
        }
    }
    x.push_str("    </Connections>\n</OspSystemStructure>\n");
    std::fs::write(dir.join("OspSystemStructure.xml"), x)?;
    for fmu in ["HypersonicVehicle", controller] {
        std::fs::copy(out.join(format!("{fmu}.fmu")), dir.join(format!("{fmu}.fmu")))?;
    }
    Ok(dir.join("OspSystemStructure.xml"))
}

/// Scenario (b) of issue 11 (`TrackingScenario::climb_b`, the one definition): the flexible plant
/// at its Ma 7.5 / 25 km trim, commanded at t = 1 s to Ma 8.5 / 27 km, 200 s. One entry per
/// component: (instance, FMU, outputs, inputs, bindings).
type Binding = (&'static str, &'static str, String);
type Component = (&'static str, &'static str, Vec<&'static str>, Vec<&'static str>, Vec<Binding>);

fn climb_components() -> R<Vec<Component>> {
    let sc = TrackingScenario::climb_b(true)?;
    // The start state of the scenario's own setup (its trim plus its perturbation).
    let x0 = sc.setup()?.x0;
    let (v0, h0) = (format!("{:?}", x0[0]), format!("{:?}", x0[3]));
    let mut command = vec![
        ("v0", "Real", v0.clone()),
        ("h0", "Real", h0.clone()),
        ("rate_v", "Real", format!("{:?}", sc.shaping.rate_v)),
        ("rate_h", "Real", format!("{:?}", sc.shaping.rate_h)),
        ("segments", "Integer", sc.profile.len().to_string()),
    ];
    for (i, s) in sc.profile.iter().enumerate() {
        const T: [&str; 8] = ["time_1", "time_2", "time_3", "time_4", "time_5", "time_6", "time_7", "time_8"];
        const V: [&str; 8] = ["v_1", "v_2", "v_3", "v_4", "v_5", "v_6", "v_7", "v_8"];
        const H: [&str; 8] = ["h_1", "h_2", "h_3", "h_4", "h_5", "h_6", "h_7", "h_8"];
        command.push((T[i], "Real", format!("{:?}", s.time)));
        command.push((V[i], "Real", format!("{:?}", s.v)));
        command.push((H[i], "Real", format!("{:?}", s.h)));
    }
    let plant = vec![
        ("mach0", "Real", format!("{:?}", sc.mach)),
        ("h0", "Real", format!("{:?}", sc.altitude)),
        ("modes", "Integer", sc.plant.modes.to_string()),
    ];
    // The controller's reference inputs start at the command's start, so that its output after
    // initialization (u* of the law at the reference) is the start trim's input.
    let mut controller = vec![("v_ref", "Real", v0), ("h_ref", "Real", h0)];
    // Every design value of the scenario, not the FMU's defaults: grid, weights, limits, model.
    let waverider::sim::tracking::LawSpec::Scheduled { machs, altitudes } = &sc.law else {
        return Err("the climb scenario's law is not a schedule".into());
    };
    let axis = |a: &[f64]| (a[0], a[a.len() - 1], if a.len() > 1 { a[1] - a[0] } else { 1.0 });
    let ((m0, m1, ms), (a0, a1, as_)) = (axis(machs), axis(altitudes));
    let grid = ["mach_min", "mach_max", "mach_step", "altitude_min", "altitude_max", "altitude_step"];
    for (n, v) in grid.into_iter().zip([m0, m1, ms, a0, a1, as_]) {
        controller.push((n, "Real", format!("{v:?}")));
    }
    let w = &sc.weights;
    let wv = [w.q_v, w.q_alpha, w.q_q, w.q_h, w.q_theta, w.q_eta, w.r_phi, w.r_delta_e];
    for (n, v) in waverider::settings::ranges::WEIGHT_NAMES.into_iter().zip(wv) {
        controller.push((n, "Real", format!("{v:?}")));
    }
    controller.push(("q_int_v", "Real", format!("{:?}", sc.integral.q_int_v)));
    controller.push(("q_int_h", "Real", format!("{:?}", sc.integral.q_int_h)));
    for (n, v) in waverider::settings::ranges::LIMIT_NAMES.into_iter().zip(sc.limits) {
        controller.push((n, "Real", format!("{v:?}")));
    }
    let model = if sc.design.modes > 0 {
        waverider::fmi::slaves::lqi::DESIGN_FLEXIBLE
    } else {
        waverider::fmi::slaves::lqi::DESIGN_RIGID
    };
    controller.push(("design_model", "Integer", model.to_string()));
    let refs = vec!["v_ref", "h_ref"];
    let mut ctrl_in: Vec<&str> = STATE_NAMES.to_vec();
    ctrl_in.extend(&refs);
    Ok(vec![
        ("command", "Command", refs.clone(), vec![], command),
        ("controller", "LqiScheduled", INPUT_NAMES.to_vec(), ctrl_in, controller),
        ("plant", "HypersonicVehicle", STATE_NAMES.to_vec(), INPUT_NAMES.to_vec(), plant),
    ])
}

/// (from instance, to instance, variable) of the climb system.
fn climb_connections() -> Vec<(&'static str, &'static str, &'static str)> {
    let mut c: Vec<_> = ["v_ref", "h_ref"].into_iter().map(|n| ("command", "controller", n)).collect();
    c.extend(STATE_NAMES.iter().map(|&n| ("plant", "controller", n)));
    c.extend(INPUT_NAMES.iter().map(|&n| ("controller", "plant", n)));
    c
}

const CLIMB: &str = "climb-lqi-scheduled";
const CLIMB_DESCRIPTION: &str = "Scenario (b) of issue 11: Command (Ma 7.5 / 25 km to Ma 8.5 / 27 km from t = 1 s, rate-limited) -> LqiScheduled <-> HypersonicVehicle (flexible, from its Ma 7.5 / 25 km trim), 200 s";

/// dist/ssp/climb-lqi-scheduled.ssp (SSP 1.0, like write_ssp).
fn write_climb_ssp(out: &Path) -> R<PathBuf> {
    let comps = climb_components()?;
    let id = ssd::ident(CLIMB)?;
    let mut ssd = format!(
        "{}<ssd:System name=\"{id}\" description=\"{}\">\n    <ssd:Elements>\n",
        ssd_head(&id),
        esc(CLIMB_DESCRIPTION)
    );
    for (inst, fmu, outs, ins, _) in &comps {
        let _ = write!(
            ssd,
            "      <ssd:Component name=\"{inst}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{fmu}.fmu\">\n{}        \
             <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"resources/{inst}.ssv\"/>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n",
            connectors(outs, ins)
        );
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (from, to, n) in climb_connections() {
        let _ = writeln!(
            ssd,
            "      <ssd:Connection startElement=\"{from}\" startConnector=\"{n}\" endElement=\"{to}\" endConnector=\"{n}\"/>"
        );
    }
    ssd_tail(&mut ssd, &id, waverider::sim::tracking::HORIZON_B);
    let parts: Vec<_> = comps.iter().map(|(inst, fmu, _, _, params)| (*inst, *fmu, params.as_slice())).collect();
    write_ssp_archive(out, CLIMB, &ssd, &parts, Entries::PerComponent)
}

/// dist/osp/climb-lqi-scheduled/ (like write_osp).
fn write_climb_osp(out: &Path) -> R<PathBuf> {
    let dir = out.join("osp").join(CLIMB);
    std::fs::create_dir_all(&dir)?;
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<OspSystemStructure xmlns=\"http://opensimulationplatform.com/MSMI/OSPSystemStructure\" version=\"0.1\">\n    \
         <StartTime>0.0</StartTime>\n    <BaseStepSize>0.005</BaseStepSize>\n    <Algorithm>fixedStep</Algorithm>\n    <Simulators>\n",
    );
    for (inst, fmu, _, _, params) in climb_components()? {
        let _ = writeln!(x, "        <Simulator name=\"{inst}\" source=\"{fmu}.fmu\">\n            <InitialValues>");
        for (n, ty, v) in &params {
            let _ = writeln!(x, "                <InitialValue variable=\"{n}\"><{ty} value=\"{v}\"/></InitialValue>");
        }
        x.push_str("            </InitialValues>\n        </Simulator>\n");
        std::fs::copy(out.join(format!("{fmu}.fmu")), dir.join(format!("{fmu}.fmu")))?;
    }
    x.push_str("    </Simulators>\n    <Connections>\n");
    for (from, to, n) in climb_connections() {
        let _ = writeln!(
            x,
            "        <VariableConnection>\n            <Variable simulator=\"{from}\" name=\"{n}\"/>\n            <Variable simulator=\"{to}\" name=\"{n}\"/>\n        </VariableConnection>"
        );
    }
    x.push_str("    </Connections>\n</OspSystemStructure>\n");
    std::fs::write(dir.join("OspSystemStructure.xml"), x)?;
    Ok(dir.join("OspSystemStructure.xml"))
}

fn main() {
    if let Err(e) = run() {
        eprintln!("fmu-build: error: {e}");
        std::process::exit(2);
    }
}

fn run() -> R<()> {
    let mut lib = PathBuf::from("target/release/libwaverider.so");
    let mut out = PathBuf::from("dist");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--lib" => lib = args.next().ok_or("--lib needs a path")?.into(),
            "--out" => out = args.next().ok_or("--out needs a path")?.into(),
            other => {
                return Err(format!("unknown argument '{other}'; usage: fmu-build [--lib PATH] [--out DIR]").into());
            }
        }
    }
    std::fs::create_dir_all(&out)?;
    let loops = loop_table()?;
    let shared = ls_ref::shared()?;
    for (id, what) in FMUS {
        let results = match id {
            "HypersonicVehicle" => loops.clone(),
            "LqrRigid" => gain_table(false)?,
            "LqiScheduled" => schedule_table(&shared)?,
            "Command" | "Actuators" => String::new(),
            _ => gain_table(true)?,
        };
        for fmi3 in [false, true] {
            let p = package(id, what, &lib, &out, &results, fmi3, &shared)?;
            println!("wrote {}", p.display());
        }
    }
    for (name, controller) in [("closed-loop-lqr-flexible", "LqrFlexible"), ("closed-loop-lqr-rigid", "LqrRigid")] {
        println!("wrote {}", write_ssp(&out, name, controller)?.display());
    }
    println!("wrote {}", write_osp(&out, "closed-loop-lqr-flexible", "LqrFlexible")?.display());
    println!("wrote {}", write_climb_ssp(&out)?.display());
    println!("wrote {}", write_climb_osp(&out)?.display());
    println!("wrote {}", actuated::write_ssp(&out)?.display());
    println!("wrote {}", actuated::write_osp(&out)?.display());
    println!("wrote {}", container::write(&out)?.display());
    Ok(())
}
