//! Linearisation about a trim (`linearize.rs`) and the classical flight modes.
//!
//! For the modes, the attitude perturbation is mapped to Euler-angle perturbations
//! (δη = X(η₀)⁻¹ δθ, a similarity transform, so the eigenvalues are unchanged). At a symmetric
//! trim the longitudinal set (u, w, q, θ) and the lateral set (v, p, r, φ) nearly decouple;
//! position and heading do not feed back into them (with a fixed density), so each 4×4 block
//! names its modes: short period and phugoid; roll subsidence, spiral and Dutch roll. The
//! values are the roots of the coupled system of both sets and the rotor speed: at a fixed
//! throttle the rotor speeds up with airspeed (the motor model), which feeds the thrust back
//! into the phugoid, and its own real root is the "rotor" mode.
//!
//! Modes are named by their eigenvectors, not by counting complex pairs (which called the short
//! period "phugoid" whenever the phugoid split into two real roots): in the longitudinal set the
//! phugoid is the motion in speed (and pitch) at nearly constant angle of attack, the short
//! period the motion in angle of attack and pitch rate at nearly constant speed, so the two
//! roots with the largest speed share |δu/V| / (|δu/V| + |δα|) are the phugoid. In the lateral
//! set, with the eigenvector's shares of sideslip, roll rate, yaw rate and bank
//! (|β|, |p̂|, |r̂|, |φ| over their sum; p̂ = p b / 2V, rates in stability axes), the two roots
//! with the largest sideslip-and-yaw-rate share are the Dutch roll; of the others, the one with
//! the larger roll-rate share is the roll subsidence and the other, mostly bank, the spiral. (At
//! 5.5 m/s the unstable spiral carries as large a sideslip share as the Dutch roll, 0.61 against
//! 0.60, so sideslip alone does not tell them apart.) A pair that splits into real roots keeps
//! its name with "(aperiodic)".
//!
//! The values are the coupled system's: each of its nine eigenvalues is given the name of one
//! block eigenvalue (or of the rotor's own lag) by the assignment of least total distance, so
//! that none is dropped or named twice when the rotor couples strongly.

use crate::TrimError;
use crate::model::Aircraft;
use crate::trim::Trim;
use nalgebra::{Complex, Matrix4, SMatrix, Vector4};
use serde::Serialize;

mod linearize;
pub use linearize::{
    EULER_STATE_NAMES, INPUT_NAMES, Linearization, N_INPUT, N_STATE, STATE_NAMES, linearize,
    linearize_euler,
};

/// One dynamic mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Name, from the eigenvector: "short period", "phugoid", "roll subsidence", "spiral",
    /// "dutch roll"; a pair split into two real roots is "short period (aperiodic)",
    /// "phugoid (aperiodic)" or "dutch roll (aperiodic)", a coupled roll and spiral
    /// "roll-spiral".
    pub name: String,
    /// Real part of the eigenvalue, 1/s.
    pub real_per_s: f64,
    /// Imaginary part (≥ 0; the conjugate is implied), rad/s.
    pub imag_radps: f64,
    /// Undamped natural frequency |λ|, rad/s.
    pub natural_frequency_radps: f64,
    /// Damping ratio −Re λ / |λ| (1 or −1 for real roots).
    pub damping_ratio: f64,
    /// Time constant 1/|Re λ|, s (time to e-fold).
    pub time_constant_s: f64,
    /// Damped period 2π / Im λ, s (none for real roots).
    pub period_s: Option<f64>,
    /// Re λ < 0.
    pub stable: bool,
}

impl Mode {
    fn new(name: &str, re: f64, im: f64) -> Self {
        let wn = (re * re + im * im).sqrt();
        Self {
            name: name.to_string(),
            real_per_s: re,
            imag_radps: im.abs(),
            natural_frequency_radps: wn,
            damping_ratio: if wn > 0.0 { -re / wn } else { 0.0 },
            time_constant_s: if re != 0.0 {
                1.0 / re.abs()
            } else {
                f64::INFINITY
            },
            period_s: (im.abs() > 1e-9).then(|| 2.0 * std::f64::consts::PI / im.abs()),
            stable: re < 0.0,
        }
    }
}

/// The flight modes of a trim.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlightModes {
    /// Longitudinal modes (short period first).
    pub longitudinal: Vec<Mode>,
    /// Lateral-directional modes.
    pub lateral: Vec<Mode>,
    /// Largest coupling entry between the two sets (zero at an exactly symmetric trim).
    pub coupling: f64,
}

impl FlightModes {
    /// The mode with this name, if present.
    pub fn get(&self, name: &str) -> Option<&Mode> {
        self.longitudinal
            .iter()
            .chain(&self.lateral)
            .find(|m| m.name == name)
    }
}

const LONGITUDINAL: [usize; 4] = [3, 5, 10, 7]; // u, w, q, θ
const LATERAL: [usize; 4] = [4, 9, 11, 8]; // v, p, r, φ

/// The state matrix with the attitude as Euler-angle perturbations δη = X(η₀)⁻¹ δθ, in the
/// order of [`STATE_NAMES`] with (ψ, θ, φ) at indices 6, 7, 8.
fn euler_state_matrix(aircraft: &Aircraft, trim: &Trim) -> SMatrix<f64, N_STATE, N_STATE> {
    linearize_euler(aircraft, &trim.state, &trim.controls).a
}

/// The coupled 9×9 system of (u, w, q, θ, v, p, r, φ, ω_r) whose eigenvalues the modes name.
fn coupled_matrix(az: &SMatrix<f64, N_STATE, N_STATE>) -> SMatrix<f64, 9, 9> {
    let both: [usize; 9] = [3, 5, 10, 7, 4, 9, 11, 8, 12];
    SMatrix::<f64, 9, 9>::from_fn(|i, j| az[(both[i], both[j])])
}

/// The most QR iterations an eigenvalue computation takes before it gives up: far more than a
/// 9×9 matrix of finite entries needs (a few dozen), so only a matrix of absurd entries meets it.
pub const MAX_QR_ITERATIONS: usize = 10_000;

/// The eigenvalues of a square matrix by the real Schur decomposition, bounded by
/// [`MAX_QR_ITERATIONS`]; `None` when the iteration does not converge (or an entry is not
/// finite).
fn eigenvalues<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<Vec<Complex<f64>>> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let d = nalgebra::DMatrix::from_fn(N, N, |i, j| m[(i, j)]);
    let schur = nalgebra::linalg::Schur::try_new(d, f64::EPSILON, MAX_QR_ITERATIONS)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// Linearises about a trim and names its modes.
///
/// Errors: an eigenvalue computation that does not converge within [`MAX_QR_ITERATIONS`].
pub fn flight_modes(aircraft: &Aircraft, trim: &Trim) -> Result<FlightModes, TrimError> {
    let no_convergence = |what| TrimError::EigenvaluesNoConvergence {
        what,
        airspeed_mps: trim.airspeed_mps,
        iterations: MAX_QR_ITERATIONS,
    };
    let az = euler_state_matrix(aircraft, trim);
    let block = |idx: &[usize; 4]| Matrix4::from_fn(|i, j| az[(idx[i], idx[j])]);
    let mut coupling: f64 = 0.0;
    for &i in &LONGITUDINAL {
        for &j in &LATERAL {
            coupling = coupling.max(az[(i, j)].abs()).max(az[(j, i)].abs());
        }
    }
    let half_span = 0.5 * aircraft.airframe().wing.span_m;
    let longitudinal = classify_longitudinal(&block(&LONGITUDINAL))
        .ok_or_else(|| no_convergence("longitudinal block"))?;
    let lateral = classify_lateral(
        &block(&LATERAL),
        trim.airspeed_mps,
        trim.alpha_rad,
        half_span,
    )
    .ok_or_else(|| no_convergence("lateral block"))?;
    // The blocks name the modes; the values come from the coupled 9×9 system (the propeller's
    // gyroscopic moment and the aileron that holds its torque couple the two sets; the rotor
    // speed feeds the thrust back).
    let coupled =
        eigenvalues(&coupled_matrix(&az)).ok_or_else(|| no_convergence("coupled system"))?;
    let (longitudinal, lateral) =
        values_from_coupled(&longitudinal, &lateral, az[(12, 12)], &coupled);
    Ok(FlightModes {
        longitudinal,
        lateral,
        coupling,
    })
}

/// The assignment of `n` rows to `n` columns of least total cost (exhaustive, with the partial
/// sum as the bound: n ≤ 9 here, a few thousand nodes).
fn least_cost_assignment<const N: usize>(cost: &[[f64; N]; N]) -> [usize; N] {
    fn search<const N: usize>(
        cost: &[[f64; N]; N],
        row: usize,
        sum: f64,
        used: &mut [bool; N],
        current: &mut [usize; N],
        best: &mut (f64, [usize; N]),
    ) {
        if sum >= best.0 {
            return;
        }
        if row == N {
            *best = (sum, *current);
            return;
        }
        for col in 0..N {
            if !used[col] {
                used[col] = true;
                current[row] = col;
                search(cost, row + 1, sum + cost[row][col], used, current, best);
                used[col] = false;
            }
        }
    }
    // Start from the identity's cost so that the bound prunes from the first leaf on.
    let identity: [usize; N] = std::array::from_fn(|i| i);
    let mut best = (
        (0..N).map(|i| cost[i][i]).sum::<f64>() * (1.0 + 1e-12) + 1e-300,
        identity,
    );
    search(cost, 0, 0.0, &mut [false; N], &mut [0; N], &mut best);
    best.1
}

/// Names every eigenvalue of the coupled system: each gets the name of one block eigenvalue
/// (or the rotor's own root), by the assignment of least total distance |λ_coupled − λ_block|,
/// so that no eigenvalue is left out or named twice however strongly the rotor couples.
///
/// There are nine of each: the eight block eigenvalues (a pair counts twice) and the rotor's
/// decoupled lag `rotor_root` (∂ω̇_r/∂ω_r). A conjugate pair is one oscillatory mode and takes
/// the name its upper member was given; a real root of a name that was a pair in its block, or
/// one of two real roots of one name, is its aperiodic mode, "(aperiodic)"; so a block's aperiodic phugoid that the coupling turns into a slow
/// oscillation is reported as that oscillation.
fn values_from_coupled(
    longitudinal: &[Mode],
    lateral: &[Mode],
    rotor_root: f64,
    coupled: &[nalgebra::Complex<f64>],
) -> (Vec<Mode>, Vec<Mode>) {
    use nalgebra::Complex;
    let base = |name: &str| name.trim_end_matches(" (aperiodic)").to_string();
    // (set: 0 longitudinal, 1 lateral; base name; eigenvalue) for every block eigenvalue.
    let mut wanted: Vec<(usize, String, Complex<f64>)> = Vec::new();
    for (set, modes) in [longitudinal, lateral].iter().enumerate() {
        for m in modes.iter() {
            wanted.push((set, base(&m.name), Complex::new(m.real_per_s, m.imag_radps)));
            if m.imag_radps != 0.0 {
                wanted.push((
                    set,
                    base(&m.name),
                    Complex::new(m.real_per_s, -m.imag_radps),
                ));
            }
        }
    }
    wanted.push((0, "rotor".to_string(), Complex::new(rotor_root, 0.0)));
    // The blocks' eigenvalues number nine with the rotor's; pad defensively (never in
    // practice) with far-away entries, so that the assignment is square.
    wanted.truncate(9);
    while wanted.len() < 9 {
        wanted.push((0, "unnamed".to_string(), Complex::new(f64::MAX, 0.0)));
    }
    let mut cost = [[0.0; 9]; 9];
    for (w, (_, _, z)) in wanted.iter().enumerate() {
        for (k, c) in coupled.iter().enumerate() {
            cost[w][k] = (c - z).norm().min(1e300);
        }
    }
    let to_coupled = least_cost_assignment(&cost);
    let mut name_of = [0usize; 9];
    for (w, &k) in to_coupled.iter().enumerate() {
        name_of[k] = w;
    }
    // A pair is one mode, named by its upper member: the roots with Im ≥ 0 are named.
    let upper: Vec<usize> = (0..9).filter(|&k| coupled[k].im >= -1e-9).collect();
    let mut out = (Vec::new(), Vec::new());
    let mut named_roots = [false; 9];
    for &k in &upper {
        if named_roots[k] {
            continue;
        }
        let (set, name, _) = &wanted[name_of[k]];
        // All upper coupled roots of this name (and set).
        let mine: Vec<usize> = upper
            .iter()
            .copied()
            .filter(|&j| {
                let (s2, n2, _) = &wanted[name_of[j]];
                s2 == set && n2 == name
            })
            .collect();
        let list = if *set == 0 { &mut out.0 } else { &mut out.1 };
        let reals = mine
            .iter()
            .filter(|&&j| coupled[j].im.abs() <= 1e-9)
            .count();
        // A real root of a mode that was a pair in its block is that mode split (aperiodic).
        let was_pair = wanted
            .iter()
            .any(|(s2, n2, z)| s2 == set && n2 == name && z.im != 0.0);
        for &j in &mine {
            named_roots[j] = true;
            let z = coupled[j];
            if z.im.abs() > 1e-9 {
                list.push(Mode::new(name, z.re, z.im));
            } else if reals > 1 || was_pair {
                list.push(Mode::new(&format!("{name} (aperiodic)"), z.re, 0.0));
            } else {
                list.push(Mode::new(name, z.re, 0.0));
            }
        }
    }
    (out.0, out.1)
}

/// One root of a 4×4 block (a complex pair is one root with Im > 0) and its eigenvector.
struct Root {
    re: f64,
    im: f64,
    vector: Vector4<Complex<f64>>,
}

impl Root {
    /// How many eigenvalues it stands for.
    fn count(&self) -> usize {
        if self.im != 0.0 { 2 } else { 1 }
    }
}

/// The roots of a block with their eigenvectors (inverse iteration at the eigenvalue, shifted
/// by a relative 1e-9 so that the shifted matrix is invertible).
fn roots(m: &Matrix4<f64>) -> Option<Vec<Root>> {
    let eig = eigenvalues(m)?;
    let scale = 1.0 + eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mc = m.map(|x| Complex::new(x, 0.0));
    let mut out = Vec::new();
    for z in eig.iter() {
        let real = z.im.abs() <= 1e-9 * scale;
        if !real && z.im < 0.0 {
            continue;
        }
        let lambda = if real { Complex::new(z.re, 0.0) } else { *z };
        let shift = lambda + Complex::new(1e-9 * scale, 0.0);
        let a = mc - Matrix4::<Complex<f64>>::identity() * shift;
        let lu = a.lu();
        // A start vector with no special alignment to the state axes.
        let mut v = Vector4::new(
            Complex::new(1.0, 0.3),
            Complex::new(-0.7, 0.5),
            Complex::new(0.4, -0.9),
            Complex::new(0.8, 0.2),
        );
        for _ in 0..3 {
            match lu.solve(&v) {
                Some(next) if next.norm() > 0.0 && next.norm().is_finite() => {
                    v = next.unscale(next.norm());
                }
                _ => break,
            }
        }
        out.push(Root {
            re: lambda.re,
            im: if real { 0.0 } else { lambda.im },
            vector: v,
        });
    }
    Some(out)
}

/// Splits roots into those standing for the two eigenvalues with the largest `score`, and the
/// rest (each list ordered by descending score).
fn take_two_by(mut roots: Vec<Root>, score: impl Fn(&Root) -> f64) -> (Vec<Root>, Vec<Root>) {
    roots.sort_by(|a, b| score(b).total_cmp(&score(a)));
    let mut first = Vec::new();
    let mut rest = Vec::new();
    let mut taken = 0;
    for r in roots {
        if taken + r.count() <= 2 {
            taken += r.count();
            first.push(r);
        } else {
            rest.push(r);
        }
    }
    (first, rest)
}

fn named(roots: &[Root], name: &str) -> Vec<Mode> {
    roots
        .iter()
        .map(|r| {
            if r.im != 0.0 {
                Mode::new(name, r.re, r.im)
            } else {
                Mode::new(&format!("{name} (aperiodic)"), r.re, 0.0)
            }
        })
        .collect()
}

/// Longitudinal block in (u, w, q, θ): phugoid by speed share (δu / V against δw / V ≈ δα;
/// V cancels in the share).
fn classify_longitudinal(m: &Matrix4<f64>) -> Option<Vec<Mode>> {
    let speed_share = |r: &Root| {
        let (u, a) = (r.vector[0].norm(), r.vector[1].norm());
        if u + a > 0.0 { u / (u + a) } else { 0.0 }
    };
    let (phugoid, rest) = take_two_by(roots(m)?, speed_share);
    let mut out = named(&rest, "short period");
    out.extend(named(&phugoid, "phugoid"));
    Some(out)
}

/// Lateral block in (v, p, r, φ) at airspeed `v` for a half span `b/2`: Dutch roll by
/// sideslip share, then roll subsidence by roll-rate share.
fn classify_lateral(
    m: &Matrix4<f64>,
    airspeed_mps: f64,
    alpha_rad: f64,
    half_span_m: f64,
) -> Option<Vec<Mode>> {
    // Rates in stability axes: at a high angle of attack a body-axis roll is partly a yaw about
    // the airflow and carries sideslip; a roll about the airflow does not.
    let (sa, ca) = libm::sincos(alpha_rad);
    let parts = |r: &Root| {
        let v = airspeed_mps.max(1e-9);
        let (p, rr) = (r.vector[1], r.vector[2]);
        [
            r.vector[0].norm() / v,
            (p * ca + rr * sa).norm() * half_span_m / v,
            (rr * ca - p * sa).norm() * half_span_m / v,
            r.vector[3].norm(),
        ]
    };
    // Shares of (β, p̂, r̂, φ) in the eigenvector.
    let shares = |r: &Root| {
        let x = parts(r);
        let sum: f64 = x.iter().sum();
        if sum > 0.0 {
            x.map(|c| c / sum)
        } else {
            [0.0; 4]
        }
    };
    let (dutch, mut rest) = take_two_by(roots(m)?, |r| {
        let s = shares(r);
        s[0] + s[2]
    });
    rest.sort_by(|a, b| shares(b)[1].total_cmp(&shares(a)[1]));
    let mut out = Vec::new();
    match rest.as_slice() {
        [roll, spiral] if roll.im == 0.0 && spiral.im == 0.0 => {
            out.push(Mode::new("roll subsidence", roll.re, 0.0));
            out.push(Mode::new("spiral", spiral.re, 0.0));
        }
        _ => out.extend(named(&rest, "roll-spiral")),
    }
    out.extend(named(&dutch, "dutch roll"));
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames;
    use crate::trim::{TrimRequest, trim};

    #[test]
    fn eigenvalues_are_bounded_and_refuse_what_is_not_finite() {
        let m = SMatrix::<f64, 4, 4>::from_diagonal(&Vector4::new(-1.0, -2.0, -3.0, -4.0));
        let mut re: Vec<f64> = eigenvalues(&m).unwrap().iter().map(|z| z.re).collect();
        re.sort_by(f64::total_cmp);
        assert_eq!(re, [-4.0, -3.0, -2.0, -1.0]);
        let mut bad = m;
        bad[(1, 2)] = f64::NAN;
        assert_eq!(eigenvalues(&bad), None);
    }

    #[test]
    fn braver_has_the_five_classical_modes() {
        let ac = Aircraft::default();
        let t = trim(&ac, &TrimRequest::level(10.0)).unwrap();
        let modes = flight_modes(&ac, &t).unwrap();
        for name in [
            "short period",
            "phugoid",
            "roll subsidence",
            "spiral",
            "dutch roll",
        ] {
            assert!(modes.get(name).is_some(), "missing {name}: {modes:#?}");
        }
        let sp = modes.get("short period").unwrap();
        let ph = modes.get("phugoid").unwrap();
        assert!(sp.stable && ph.natural_frequency_radps < sp.natural_frequency_radps);
        assert!(modes.get("roll subsidence").unwrap().stable);
        assert!(modes.get("dutch roll").unwrap().stable);
        // The propeller's gyroscopic moment couples pitch and yaw rates a little.
        assert!(modes.coupling < 2.0, "coupling {}", modes.coupling);
        // Phugoid: Lanchester's scaling ω ∝ 1/V, below his √2 g / V (which assumes an
        // infinitely stiff short period).
        let t14 = trim(&ac, &TrimRequest::level(14.0)).unwrap();
        let ph14 = flight_modes(&ac, &t14)
            .unwrap()
            .get("phugoid")
            .unwrap()
            .clone();
        let (wv10, wv14) = (
            ph.natural_frequency_radps * 10.0,
            ph14.natural_frequency_radps * 14.0,
        );
        assert!((wv10 / wv14 - 1.0).abs() < 0.1, "ω V: {wv10} vs {wv14}");
        let lanchester = std::f64::consts::SQRT_2 * 9.80665 / 10.0;
        assert!(ph.natural_frequency_radps < lanchester, "{ph:?}");
        assert!(ph.damping_ratio > 0.0 && ph.damping_ratio < 0.5);
    }

    #[test]
    fn only_the_propeller_couples_longitudinal_and_lateral() {
        // A vanishing rotor inertia (zero is not a valid airframe: the rotor would have no
        // dynamics) removes the gyroscopic terms. What couples then is the motor's reaction
        // torque, through the aileron that holds it at trim: its roll moment grows with q̄, so
        // ṗ depends on u and w. The coupling is proportional to that aileron: a propeller with a
        // third less torque needs a third less aileron and couples a third less.
        let coupling_per_aileron = |power_coefficient: f64| {
            let mut airframe = crate::Airframe::default();
            airframe.propulsion.rotor_inertia_kgm2 = 1e-12;
            airframe.propulsion.static_power_coefficient = power_coefficient;
            let ac = Aircraft::new(airframe);
            let t = trim(&ac, &TrimRequest::level(10.0)).unwrap();
            assert!(t.aileron_rad.abs() > 1e-3, "{}", t.aileron_rad);
            flight_modes(&ac, &t).unwrap().coupling / t.aileron_rad.abs()
        };
        let (a, b) = (coupling_per_aileron(0.045), coupling_per_aileron(0.030));
        assert!((a / b - 1.0).abs() < 0.01, "{a} vs {b}");
    }

    #[test]
    fn the_rotor_speeding_up_with_airspeed_lowers_the_phugoid_damping() {
        // At a fixed throttle the DC motor lets the rotor speed up as the airplane does, so the
        // thrust falls less with speed than at a frozen rotor speed and the phugoid loses some
        // of its speed damping: at 10 m/s ζ = 0.2131 (λ = −0.193 ± 0.886 i) against 0.2230
        // with the rotor speed held. The rotor's own root is −7.74 /s.
        let ac = Aircraft::default();
        let t = trim(&ac, &TrimRequest::level(10.0)).unwrap();
        let modes = flight_modes(&ac, &t).unwrap();
        let phugoid = modes.get("phugoid").unwrap().clone();
        assert!((phugoid.damping_ratio - 0.2131).abs() < 5e-4, "{phugoid:?}");
        let rotor = modes.get("rotor").expect("the rotor's mode");
        assert!((rotor.real_per_s + 7.737).abs() < 0.01, "{rotor:?}");
        // The same airplane with the rotor speed frozen: the 8×8 system without it.
        let lin = linearize(&ac, &t.state, &t.controls);
        let x_inv = frames::euler_rates_to_body(&t.state.euler())
            .try_inverse()
            .unwrap();
        let mut tr = SMatrix::<f64, N_STATE, N_STATE>::identity();
        let mut tr_inv = tr;
        tr.fixed_view_mut::<3, 3>(6, 6).copy_from(&x_inv);
        tr_inv
            .fixed_view_mut::<3, 3>(6, 6)
            .copy_from(&frames::euler_rates_to_body(&t.state.euler()));
        let az = tr * lin.a * tr_inv;
        let idx = [3, 5, 10, 7, 4, 9, 11, 8];
        let frozen =
            SMatrix::<f64, 8, 8>::from_fn(|i, j| az[(idx[i], idx[j])]).complex_eigenvalues();
        let held = frozen
            .iter()
            .filter(|z| z.im > 0.5 && z.im < 1.2)
            .map(|z| -z.re / z.norm())
            .next()
            .expect("the frozen-rotor phugoid");
        assert!((held - 0.2230).abs() < 5e-4, "{held}");
        assert!(phugoid.damping_ratio < held);
    }

    #[test]
    fn downwash_lag_damps_the_short_period() {
        // C_mα̇ = C_mq dε/dα and C_Lα̇: at 10 m/s the short period's damping ratio was 0.814
        // without them (λ = −12.0 ± 8.55 i) and 0.9955 with them at the far-wake downwash
        // dε/dα = 0.46 (λ = −14.3 ± 1.36 i); with DATCOM's 0.34 at the tail's distance it is
        // 0.906 (λ = −13.83 ± 6.48 i), and 0.922 (λ = −13.82 ± 5.82 i) once the fuselage's
        // destabilising Munk moment is in C_mα; 0.910 (λ = −13.82 ± 6.29 i) with Multhopp's
        // fuselage moment (a third of the plain Munk moment's).
        let ac = Aircraft::default();
        let d = ac.aero();
        assert!((d.c_pitch_alpha_dot / (d.c_pitch_q * d.downwash_gradient) - 1.0).abs() < 1e-12);
        assert!((d.c_lift_alpha_dot / (d.c_lift_q * d.downwash_gradient) - 1.0).abs() < 1e-12);
        let t = trim(&ac, &TrimRequest::level(10.0)).unwrap();
        let sp = flight_modes(&ac, &t)
            .unwrap()
            .get("short period")
            .unwrap()
            .clone();
        assert!((sp.damping_ratio - 0.9102).abs() < 0.002, "{sp:?}");
        assert!((sp.real_per_s + 13.82).abs() < 0.05, "{sp:?}");
    }

    #[test]
    fn an_aperiodic_phugoid_is_not_called_the_short_period() {
        // A fully charged 4S battery (16.8 V) trims at 26 m/s, where the phugoid splits into two
        // real roots (−0.606 and −0.247 /s) while the short period stays a pair
        // (−35.9 ± 16.3i /s; ± 15.1i with the plain Munk moment of the fuselage). (At 24 m/s the rotor's feedback keeps a slow pair, −0.394 ±
        // 0.050i, which the blocks alone called aperiodic.)
        // Counting complex pairs called that pair "phugoid" and the slow roots "short period".
        let mut airframe = crate::Airframe::default();
        airframe.propulsion.battery_voltage_v = 16.8;
        let ac = Aircraft::new(airframe);
        let t = trim(&ac, &TrimRequest::level(26.0)).unwrap();
        let modes = flight_modes(&ac, &t).unwrap();
        let sp = modes.get("short period").expect("short period");
        assert!((sp.real_per_s + 35.90).abs() < 0.05, "{sp:?}");
        assert!((sp.imag_radps - 16.30).abs() < 0.05, "{sp:?}");
        let slow: Vec<f64> = modes
            .longitudinal
            .iter()
            .filter(|m| m.name == "phugoid (aperiodic)")
            .map(|m| m.real_per_s)
            .collect();
        assert_eq!(slow.len(), 2, "{modes:#?}");
        assert!(slow.iter().any(|r| (r + 0.606).abs() < 0.01), "{slow:?}");
        assert!(slow.iter().any(|r| (r + 0.247).abs() < 0.01), "{slow:?}");
        assert!(modes.get("phugoid").is_none());
        // The lateral modes are unaffected.
        for name in ["roll subsidence", "spiral", "dutch roll"] {
            assert!(modes.get(name).is_some(), "{name}: {modes:#?}");
        }
    }

    #[test]
    fn classical_modes_are_named_at_every_speed_of_the_envelope() {
        // From just above the stall to full throttle, the default Braver has all five modes,
        // and the phugoid is always the slower longitudinal pair.
        let ac = Aircraft::default();
        for v in [5.5, 7.0, 10.0, 14.0, 17.0] {
            let t = trim(&ac, &TrimRequest::level(v)).unwrap();
            let modes = flight_modes(&ac, &t).unwrap();
            let sp = modes
                .get("short period")
                .unwrap_or_else(|| panic!("{v}: {modes:#?}"));
            let ph = modes
                .get("phugoid")
                .unwrap_or_else(|| panic!("{v}: {modes:#?}"));
            assert!(
                ph.natural_frequency_radps < 0.2 * sp.natural_frequency_radps,
                "{v}"
            );
            let roll = modes.get("roll subsidence").unwrap();
            let spiral = modes.get("spiral").unwrap();
            assert!(
                roll.real_per_s.abs() > 10.0 * spiral.real_per_s.abs(),
                "{v}"
            );
            assert!(modes.get("dutch roll").is_some(), "{v}");
        }
    }

    #[test]
    fn every_eigenvalue_gets_one_name_when_the_rotor_couples_strongly() {
        // With 12× the rotor's inertia at 7 m/s the nearest-eigenvalue matching lost the rotor
        // and the Dutch roll; with 15× the short period, and named the rotor's root "dutch
        // roll (aperiodic)" twice. The assignment names all nine eigenvalues once each.
        for factor in [1.0, 12.0, 15.0] {
            let mut af = crate::Airframe::default();
            af.propulsion.rotor_inertia_kgm2 *= factor;
            let ac = Aircraft::new(af);
            let t = trim(&ac, &TrimRequest::level(7.0)).unwrap();
            let modes = flight_modes(&ac, &t).unwrap();
            // Every eigenvalue once: a pair counts twice.
            let all: Vec<&Mode> = modes.longitudinal.iter().chain(&modes.lateral).collect();
            let count: usize = all
                .iter()
                .map(|m| if m.imag_radps > 0.0 { 2 } else { 1 })
                .sum();
            assert_eq!(count, 9, "{factor}×: {modes:#?}");
            let eig = coupled_matrix(&euler_state_matrix(&ac, &t)).complex_eigenvalues();
            for z in eig.iter() {
                let hits = all
                    .iter()
                    .filter(|m| {
                        (Complex::new(m.real_per_s, m.imag_radps) - Complex::new(z.re, z.im.abs()))
                            .norm()
                            < 1e-6 * (1.0 + z.norm())
                    })
                    .count();
                assert_eq!(hits, 1, "{factor}×: {z} named {hits} times: {modes:#?}");
            }
            // Every mode of the blocks and the rotor keeps its name on some root.
            for name in [
                "short period",
                "phugoid",
                "roll subsidence",
                "spiral",
                "dutch roll",
                "rotor",
            ] {
                let n = all
                    .iter()
                    .filter(|m| m.name.trim_end_matches(" (aperiodic)") == name)
                    .count();
                assert!(n >= 1, "{factor}×: no {name}: {modes:#?}");
            }
            // Measured at 15×: rotor −0.511, Dutch roll (aperiodic) −6.32 (−0.510 and −2.70
            // before the lifting-line roll damping, sidewash and Multhopp's fuselage moment).
            if factor == 15.0 {
                let dr = modes.get("dutch roll (aperiodic)").unwrap();
                assert!((dr.real_per_s + 6.317).abs() < 1e-3, "{dr:?}");
                let rotor = modes.get("rotor").unwrap();
                assert!((rotor.real_per_s + 0.511).abs() < 1e-3, "{rotor:?}");
            }
        }
    }
}
