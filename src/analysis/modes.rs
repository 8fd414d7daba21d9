//! Eigenvalues of the linearization and their classification, MODEL.md (S-10.3).

use nalgebra::DMatrix;
use serde::Serialize;

/// One mode: one eigenvalue per conjugate pair (the one with Im ≥ 0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Real part of the eigenvalue [1/s].
    pub re: f64,
    /// Imaginary part of the eigenvalue [rad/s].
    pub im: f64,
    /// ζ = −Re λ / |λ|.
    pub damping: f64,
    /// ω_n = |λ| [rad/s].
    pub frequency: f64,
    /// phugoid, short period, altitude, 1st/2nd/3rd aeroelastic.
    pub mode: String,
}

/// Eigenvalues of a real square matrix as (re, im) pairs, from its real Schur form. None if the
/// matrix is not finite or the QR iteration does not converge in 100 n iterations (nalgebra's
/// `complex_eigenvalues` iterates without limit: with a non-finite matrix it never returns, which
/// the call-sequence fuzzer found through extreme LQR weights).
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<(f64, f64)>> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let schur = nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 100 * a.nrows().max(1))?;
    Some(schur.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect())
}

/// Classify the eigenvalues of A, MODEL.md (S-10.3). Order: phugoid, short period, altitude,
/// aeroelastic 1st..3rd; within a class by ascending ω_n. None as for [`eigenvalues`].
pub fn classify(a: &DMatrix<f64>) -> Option<Vec<Mode>> {
    let ev = eigenvalues(a)?;
    // Schur pairs are exact conjugates; a tiny relative imaginary part counts as real.
    let mut modes: Vec<Mode> = ev
        .iter()
        .filter(|(re, im)| *im > 0.0 || im.abs() <= 1e-12 * re.abs())
        .map(|&(re, im)| {
            let im = if im > 0.0 && im > 1e-12 * re.abs() { im } else { 0.0 };
            let wn = re.hypot(im);
            Mode { re, im, damping: if wn > 0.0 { -re / wn } else { 0.0 }, frequency: wn, mode: String::new() }
        })
        .collect();
    modes.sort_by(|a, b| a.frequency.total_cmp(&b.frequency));
    let mut ae = 0;
    for m in modes.iter_mut() {
        m.mode = if m.im != 0.0 {
            if m.frequency > 10.0 {
                ae += 1;
                match ae {
                    1 => "1st aeroelastic".into(),
                    2 => "2nd aeroelastic".into(),
                    3 => "3rd aeroelastic".into(),
                    k => format!("{k}th aeroelastic"),
                }
            } else {
                "phugoid".into()
            }
        } else if m.frequency > 0.3 {
            "short period".into()
        } else {
            "altitude".into()
        };
    }
    let rank = |m: &Mode| match m.mode.as_str() {
        "phugoid" => 0,
        "short period" => 1,
        "altitude" => 2,
        _ => 3,
    };
    modes.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.frequency.total_cmp(&b.frequency)));
    Some(modes)
}
