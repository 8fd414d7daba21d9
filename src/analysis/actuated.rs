//! The plant with the actuators in series (issue 26; [`crate::model::actuators`]): the linear
//! model of `linearize`/`modes` (the 11 or 5 plant states followed by `delta_e_act`,
//! `delta_e_act_dot`, `phi_act`), its modes, and the two loops of `margins`.
//!
//! * **Linear model**: the actuators inside their limits, A = [[A_p, B_p C_a], [0, A_a]],
//!   `B = [[0], [B_a]]` ([`Actuators::augment`]); no delay (it is not an ODE).
//! * **Continuous loop**: that model with the gain on the plant states and the delay taken
//!   exactly as e^{−jωτ} ([`LoopModel::delay`]).
//! * **Sampled loop**: the loop the native simulation and the three-FMU co-simulation fly
//!   (gauss-seidel: controller, actuators, plant), exact at the samples. The command c_k = K x_k
//!   holds on [t_k, t_k+1); the actuators see it delayed by τ = (m + f) h (m whole steps, a
//!   fraction f ∈ [0, 1)): over [t_k, t_k+1) the command c_{k−m−1} on the first f h and c_{k−m}
//!   after, so z_{k+1} = Φ_a z_k + Γ₁ c_{k−m−1} + Γ₀ c_{k−m} with Γ₀ = G((1 − f) h),
//!   Γ₁ = e^{A_a (1−f) h} G(f h), G(t) = ∫₀ᵗ e^{A_a s} ds B_a. The plant holds the actuators'
//!   output at the end of the interval (they are stepped before it), x_{k+1} = Φ_p x_k +
//!   Γ_p C_a z_{k+1}. The past commands c_{k−1} .. c_{k−M} are states (M = m, or m + 1 with a
//!   fraction), after the plant's, the actuators' and the LQI's integrators (forward Euler, as
//!   [`LoopModel::sampled`]).

use super::lqi::IntegralWeights;
use super::lqi::TRACKED;
use super::lqr::Weights;
use super::margins::{Law, LoopModel, MarginsError, Report, analyse_with};
use super::modes::{Mode, classify};
use super::schedule::InputLimits;
use crate::model::Vehicle;
use crate::model::actuators::Actuators;
use nalgebra::DMatrix;

/// The plant (A_p, B_p) with the actuators in series: (A, B) of n_p + 3 states.
pub fn linear_model(a_p: &DMatrix<f64>, b_p: &DMatrix<f64>, act: &Actuators) -> (DMatrix<f64>, DMatrix<f64>) {
    act.augment(a_p, b_p)
}

/// The modes of the plant with the actuators: the plant's, classified as without them
/// ([`classify`]), then the servo's pair (`servo`) and the valve's root (`fuel valve`). The
/// composite A is block triangular, so these are its eigenvalues.
pub fn classify_actuated(a_p: &DMatrix<f64>, act: &Actuators) -> Option<Vec<Mode>> {
    let mut modes = classify(a_p)?;
    let (aa, _, _) = act.linear();
    let aa = DMatrix::from_fn(3, 3, |r, c| aa[(r, c)]);
    for mut m in classify(&aa.view((0, 0), (2, 2)).into_owned())? {
        m.mode = "servo".into();
        modes.push(m);
    }
    let mut v = classify(&aa.view((2, 2), (1, 1)).into_owned())?;
    v[0].mode = "fuel valve".into();
    modes.extend(v);
    Some(modes)
}

/// The margins of [`super::margins::analyse`] with the actuators (and their input delay) between
/// the controller and the plant: the loops are broken at the controller's output, before the delay.
#[allow(clippy::too_many_arguments)]
pub fn analyse_actuated(
    design_model: &Vehicle,
    plant: &Vehicle,
    law: Law,
    mach: f64,
    altitude: f64,
    step: f64,
    w: &Weights,
    iw: &IntegralWeights,
    limits: &InputLimits,
    actuators: Option<&Actuators>,
) -> Result<Report, MarginsError> {
    // The run settings, each checked once here (the faces spell the error: MarginsError::message).
    crate::settings::check_margins_step(step)?;
    let Some(act) = actuators else {
        return analyse_with(design_model, plant, law, mach, altitude, step, w, iw, limits, None, None);
    };
    crate::settings::check_margins_delay(act.input_delay, step)?;
    // The plant's trim must be one the actuators hold (a failed trim is analyse_with's to report).
    if let Ok(t) = super::trim(plant, mach, altitude) {
        crate::settings::check_trim_in_actuators(t.u[1], act)?;
    }
    let build = |a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>, n_int: usize| {
        Ok((continuous(a, b, k, n_int, act)?, sampled(a, b, k, n_int, act, step)?))
    };
    analyse_with(design_model, plant, law, mach, altitude, step, w, iw, limits, Some(act), Some(&build))
}

/// The continuous loop with the actuators and the delay (e^{−jωτ}).
pub fn continuous(
    a_p: &DMatrix<f64>,
    b_p: &DMatrix<f64>,
    k: &DMatrix<f64>,
    n_int: usize,
    act: &Actuators,
) -> Result<LoopModel, String> {
    let (a, b) = act.augment(a_p, b_p);
    let n_p = a_p.nrows();
    // The gain acts on the plant states only: its plant columns padded to n_p first, so that the
    // actuator states get zeros (LoopModel::new pads after the gain's own columns).
    let n_d = k.ncols().checked_sub(n_int).ok_or("the gain has fewer columns than integrators")?;
    if n_d > n_p {
        return Err(format!("gain {}x{} does not fit the plant ({n_p} states)", k.nrows(), k.ncols()));
    }
    let mut kk = DMatrix::zeros(2, n_p + 3 + n_int);
    kk.view_mut((0, 0), (2, n_d)).copy_from(&k.view((0, 0), (2, n_d)));
    if n_int > 0 {
        kk.view_mut((0, n_p + 3), (2, n_int)).copy_from(&k.view((0, n_d), (2, n_int)));
    }
    let mut l = LoopModel::new(&a, &b, &kk, n_int)?;
    l.delay = act.input_delay;
    Ok(l)
}

/// G(t) = ∫₀ᵗ e^{A s} ds B and e^{A t} (the block exponential of [[A, B], [0, 0]] t).
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, t: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut blk = DMatrix::zeros(n + m, n + m);
    blk.view_mut((0, 0), (n, n)).copy_from(&(a * t));
    blk.view_mut((0, n), (n, m)).copy_from(&(b * t));
    let e = blk.exp();
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned())
}

/// The sampled loop of step h with the actuators and the delay (module doc).
pub fn sampled(
    a_p: &DMatrix<f64>,
    b_p: &DMatrix<f64>,
    k: &DMatrix<f64>,
    n_int: usize,
    act: &Actuators,
    h: f64,
) -> Result<LoopModel, String> {
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("step {h} is not allowed: expected a finite number > 0"));
    }
    let n_p = a_p.nrows();
    let n_d = k.ncols().checked_sub(n_int).ok_or("the gain has fewer columns than integrators")?;
    if n_d > n_p || k.nrows() != 2 || b_p.shape() != (n_p, 2) || !(n_int == 0 || n_int == 2) {
        return Err(format!(
            "gain {}x{} ({n_int} integrators) does not fit the plant ({n_p} states)",
            k.nrows(),
            k.ncols()
        ));
    }
    // τ = (m + f) h; a fraction within 1e-9 of a whole step is that step.
    let steps = act.input_delay / h;
    let mut m = steps.floor();
    let mut f = steps - m;
    if f > 1.0 - 1e-9 {
        m += 1.0;
        f = 0.0;
    } else if f < 1e-9 {
        f = 0.0;
    }
    let m = m as usize;
    let past = m + usize::from(f > 0.0);
    let (aa, ba, ca) = act.linear();
    let aa = DMatrix::from_fn(3, 3, |r, c| aa[(r, c)]);
    let ba = DMatrix::from_fn(3, 2, |r, c| ba[(r, c)]);
    let ca = DMatrix::from_fn(2, 3, |r, c| ca[(r, c)]);
    let (phi_p, gam_p) = zoh(a_p, b_p, h);
    let (phi_a, _) = zoh(&aa, &ba, h);
    let (e_rest, g0) = zoh(&aa, &ba, (1.0 - f) * h);
    let (_, g_f) = zoh(&aa, &ba, f * h);
    let g1 = &e_rest * g_f;
    // State layout: plant, actuators, integrators, past commands c_{k-1} .. c_{k-past}.
    let (ia, ii, id) = (n_p, n_p + 3, n_p + 3 + n_int);
    let n = id + 2 * past;
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 2);
    // z_{k+1} = Φ_a z + Γ0 c_{k-m} + Γ1 c_{k-m-1}; the plant's rows add Γ_p C_a times it.
    let gpc = &gam_p * &ca;
    let mut act_rows = DMatrix::zeros(3, n);
    let mut act_in = DMatrix::zeros(3, 2);
    act_rows.view_mut((0, ia), (3, 3)).copy_from(&phi_a);
    let put = |g: &DMatrix<f64>, lag: usize, rows: &mut DMatrix<f64>, input: &mut DMatrix<f64>| {
        if lag == 0 {
            *input += g;
        } else {
            let mut v = rows.view_mut((0, id + 2 * (lag - 1)), (3, 2));
            v += g;
        }
    };
    put(&g0, m, &mut act_rows, &mut act_in);
    if f > 0.0 {
        put(&g1, m + 1, &mut act_rows, &mut act_in);
    }
    a.view_mut((ia, 0), (3, n)).copy_from(&act_rows);
    b.view_mut((ia, 0), (3, 2)).copy_from(&act_in);
    let plant_rows = &gpc * &act_rows;
    a.view_mut((0, 0), (n_p, n)).copy_from(&plant_rows);
    {
        let mut v = a.view_mut((0, 0), (n_p, n_p));
        v += &phi_p;
    }
    b.view_mut((0, 0), (n_p, 2)).copy_from(&(&gpc * &act_in));
    for (r, &i) in TRACKED.iter().enumerate().take(n_int) {
        a[(ii + r, ii + r)] = 1.0;
        a[(ii + r, i)] = h;
    }
    for lag in 0..past {
        if lag == 0 {
            b[(id, 0)] = 1.0;
            b[(id + 1, 1)] = 1.0;
        } else {
            a[(id + 2 * lag, id + 2 * (lag - 1))] = 1.0;
            a[(id + 2 * lag + 1, id + 2 * (lag - 1) + 1)] = 1.0;
        }
    }
    let mut kk = DMatrix::zeros(2, n);
    kk.view_mut((0, 0), (2, n_d)).copy_from(&k.view((0, 0), (2, n_d)));
    if n_int > 0 {
        kk.view_mut((0, ii), (2, n_int)).copy_from(&k.view((0, n_d), (2, n_int)));
    }
    Ok(LoopModel { a, b, k: kk, dt: Some(h), integrators: n_int, delay: 0.0 })
}
