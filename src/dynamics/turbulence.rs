//! Dryden turbulence, MIL-F-8785C low-altitude form, for a vehicle hovering or flying slowly in a
//! mean wind. Pure and deterministic: white noise comes from [`SimRng`] only.
//!
//! Model (h in feet, see [`DrydenScales::at_height`]):
//! - scale lengths `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`;
//! - intensities: `σ_w` is given (SIM_WIND_TURB; MIL-F-8785C puts it at `0.1·W20`),
//!   `σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4`;
//! - spectra (Ω = ω, T = L/V):
//!   `Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (T_u ω)²)`,
//!   `Φ_{v,w}(ω) = σ² (L / (π V)) (1 + 3 (T ω)²) / (1 + (T ω)²)²`,
//!   i.e. the shaping filters `H_u = 1 / (1 + T_u s)` and `H_{v,w} = (1 + √3 T s) / (1 + T s)²`
//!   up to gain, with autocorrelations `R_u(τ) = σ_u² e^{−τ/T_u}` and
//!   `R_{v,w}(τ) = σ² e^{−τ/T} (1 − τ / (2T))`.
//!
//! Discretisation: each filter is a linear stochastic differential equation driven by
//! continuous white noise, stepped by its *exact* discrete equivalent at the fixed tick
//! (`x ← Φ x + w`, `w ~ N(0, Q_d)`, `Φ = e^{AΔt}`, `Q_d = ∫₀^Δt e^{Aτ} B Bᵀ e^{Aᵀτ} dτ`, both in
//! closed form below). The sampled sequence therefore has exactly the continuous process's
//! autocorrelation at the tick times, and exactly the Dryden variance, for any `Δt·V/L`. The
//! filters run in units of their σ (unit variance); the σ's scale the output, so a change of
//! intensity with height takes effect at once and never disturbs the filters' state.
//!
//! The second-order form is realised as a cascade of two first-order lags,
//! `(1 + √3 T s)/(1 + T s)² = √3/(1 + T s) + (1 − √3)/(1 + T s)²`: `z₁` is the first lag of the
//! noise, `z₂` the lag of `z₁`, and the output is `√3 z₁ + (1 − √3) z₂`. With the noise gain
//! chosen for unit output variance the stationary covariance of `(z₁, z₂)` is
//! `[[1/2, 1/4], [1/4, 1/4]]`, independent of `T`.
//!
//! Airspeed in the filters: the caller passes the mean wind speed at the vehicle (for a
//! hovering vehicle its airspeed *is* the wind), floored at [`MIN_AIRSPEED`] so that the time
//! constants `L/V` stay finite in calm air.

use crate::rng::SimRng;

/// Floor on the airspeed V used in the shaping filters, m/s: avoids the V → 0 singularity
/// (infinite time constants) of Dryden's frozen-turbulence assumption in calm air.
pub const MIN_AIRSPEED: f64 = 1.0;

/// The heights, ft, between which the low-altitude formulas are evaluated. Below 10 ft they
/// degenerate (`L_w = h → 0`); MIL-F-8785C's low-altitude model ends at 1000 ft, where
/// `0.177 + 0.000823 h = 1` and the model becomes isotropic (`σ_u = σ_w`, `L_u = L_w`).
pub const MIN_HEIGHT_FT: f64 = 10.0;
pub const MAX_HEIGHT_FT: f64 = 1000.0;

const FT_PER_M: f64 = 1.0 / 0.3048;
const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// Dryden scale lengths and intensity ratio at one height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenScales {
    /// Longitudinal and lateral scale length `L_u = L_v`, m.
    pub length_uv: f64,
    /// Vertical scale length `L_w`, m.
    pub length_w: f64,
    /// `σ_u / σ_w = σ_v / σ_w = 1 / (0.177 + 0.000823 h)^0.4`.
    pub sigma_uv_over_w: f64,
}

impl DrydenScales {
    /// The MIL-F-8785C low-altitude values at `height_m` above the ground, with the height
    /// (in feet) clamped to [`MIN_HEIGHT_FT`, `MAX_HEIGHT_FT`].
    pub fn at_height(height_m: f64) -> Self {
        let h_ft = (height_m * FT_PER_M).clamp(MIN_HEIGHT_FT, MAX_HEIGHT_FT);
        let k = 0.177 + 0.000823 * h_ft;
        let l_uv_ft = h_ft / k.powf(1.2);
        Self {
            length_uv: l_uv_ft / FT_PER_M,
            length_w: h_ft / FT_PER_M,
            sigma_uv_over_w: 1.0 / k.powf(0.4),
        }
    }
}

/// The exact discrete step of a unit-variance first-order Gauss–Markov process
/// (`H = 1/(1 + T s)`): `z ← a z + b n`, `a = e^{−Δt/T}`, `b = √(1 − a²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FirstOrder {
    a: f64,
    b: f64,
}

impl FirstOrder {
    /// `r = Δt / T > 0`.
    fn new(r: f64) -> Self {
        Self {
            a: (-r).exp(),
            b: (-(-2.0 * r).exp_m1()).sqrt(),
        }
    }
}

/// The exact discrete step of the unit-variance cascade realising
/// `(1 + √3 T s)/(1 + T s)²`: `x ← Φ x + L n`, with `L` the Cholesky factor of `Q_d`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SecondOrder {
    a: f64,
    /// `Φ = a [[1, 0], [r, 1]]`.
    ar: f64,
    l11: f64,
    l21: f64,
    l22: f64,
}

impl SecondOrder {
    /// `r = Δt / T > 0`. With `a = e^{−r}`, the noise covariance of one step is
    /// `Q11 = (1 − a²)/2`, `Q12 = (1 − a²(1 + 2r))/4`, `Q22 = (1 − a²(1 + 2r + 2r²))/4`
    /// (the stationary covariance `[[1/2, 1/4], [1/4, 1/4]]` is then exactly invariant).
    fn new(r: f64) -> Self {
        let a = (-r).exp();
        let a2 = a * a;
        let one_minus_a2 = -(-2.0 * r).exp_m1();
        let q11 = 0.5 * one_minus_a2;
        let q12 = 0.25 * (one_minus_a2 - a2 * 2.0 * r);
        let q22 = 0.25 * (one_minus_a2 - a2 * (2.0 * r + 2.0 * r * r));
        let l11 = q11.sqrt();
        let l21 = if l11 > 0.0 { q12 / l11 } else { 0.0 };
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        Self {
            a,
            ar: a * r,
            l11,
            l21,
            l22,
        }
    }

    fn step(&self, z1: f64, z2: f64, n1: f64, n2: f64) -> (f64, f64) {
        (
            self.a * z1 + self.l11 * n1,
            self.ar * z1 + self.a * z2 + self.l21 * n1 + self.l22 * n2,
        )
    }
}

/// The turbulence generator: three shaping filters on a fixed tick, in the Dryden axes
/// (u along the mean horizontal wind, v to its right, w down).
#[derive(Clone, Debug)]
pub struct Dryden {
    rng: SimRng,
    tick_s: f64,
    /// Unit-variance states: u, then (z₁, z₂) for v and for w. `None` until the first step
    /// with a non-zero intensity, which draws them from the stationary distribution.
    state: Option<[f64; 5]>,
    /// Turbulence in the Dryden axes after the last step, m/s.
    uvw: [f64; 3],
}

impl Dryden {
    /// A generator stepping every `tick_s` seconds, drawing from `rng`.
    pub fn new(rng: SimRng, tick_s: f64) -> Self {
        Self {
            rng,
            tick_s,
            state: None,
            uvw: [0.0; 3],
        }
    }

    /// Replaces the noise source (a new seed), keeping the filters' state.
    pub fn reseed(&mut self, rng: SimRng) {
        self.rng = rng;
    }

    /// Turbulence in the Dryden axes (u along the mean wind, v right, w down) after the last
    /// step, m/s.
    pub fn uvw(&self) -> [f64; 3] {
        self.uvw
    }

    /// One tick at `height_m` above the ground, airspeed `airspeed` m/s (floored at
    /// [`MIN_AIRSPEED`]) and vertical intensity `sigma_w` m/s. An intensity of 0 (or less) gives
    /// exactly zero turbulence, draws nothing and forgets the state (the next non-zero step
    /// starts from a fresh stationary draw).
    pub fn step(&mut self, height_m: f64, airspeed: f64, sigma_w: f64) {
        if sigma_w.is_nan() || sigma_w <= 0.0 {
            self.state = None;
            self.uvw = [0.0; 3];
            return;
        }
        let scales = DrydenScales::at_height(height_m);
        let v = airspeed.max(MIN_AIRSPEED);
        let r_uv = self.tick_s * v / scales.length_uv;
        let r_w = self.tick_s * v / scales.length_w;

        let s = match self.state {
            Some(s) => {
                let n: [f64; 5] = core::array::from_fn(|_| self.rng.normal());
                let u = FirstOrder::new(r_uv);
                let lat = SecondOrder::new(r_uv);
                let vert = SecondOrder::new(r_w);
                let (v1, v2) = lat.step(s[1], s[2], n[1], n[2]);
                let (w1, w2) = vert.step(s[3], s[4], n[3], n[4]);
                [u.a * s[0] + u.b * n[0], v1, v2, w1, w2]
            }
            None => self.stationary(),
        };
        self.state = Some(s);

        let sigma_uv = sigma_w * scales.sigma_uv_over_w;
        self.uvw = [
            sigma_uv * s[0],
            sigma_uv * (SQRT_3 * s[1] + (1.0 - SQRT_3) * s[2]),
            sigma_w * (SQRT_3 * s[3] + (1.0 - SQRT_3) * s[4]),
        ];
    }

    /// A draw from the filters' stationary distribution (it does not depend on V or L).
    fn stationary(&mut self) -> [f64; 5] {
        let n: [f64; 5] = core::array::from_fn(|_| self.rng.normal());
        // Cholesky factor of [[1/2, 1/4], [1/4, 1/4]]: [[1/√2, 0], [1/(2√2), 1/(2√2)]].
        let c = core::f64::consts::FRAC_1_SQRT_2;
        [
            n[0],
            c * n[1],
            0.5 * c * (n[1] + n[2]),
            c * n[3],
            0.5 * c * (n[3] + n[4]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worked_values_of_the_world_notes() {
        // W20 = 30 kt → σ_w = 3 kt = 1.543 m/s; at 10 m: L_u 67 m, σ_u 2.91 m/s; at 50 m: 202 m, 2.46.
        let sigma_w = 0.1 * 30.0 * 0.514_444;
        let s10 = DrydenScales::at_height(10.0);
        let s50 = DrydenScales::at_height(50.0);
        assert!((s10.length_uv - 67.0).abs() < 1.0, "{s10:?}");
        assert!((s50.length_uv - 202.0).abs() < 1.5, "{s50:?}");
        assert!((sigma_w * s10.sigma_uv_over_w - 2.91).abs() < 0.02);
        assert!((sigma_w * s50.sigma_uv_over_w - 2.46).abs() < 0.02);
        assert!((s10.length_w - 10.0).abs() < 1e-9);
    }

    #[test]
    fn the_stationary_covariance_is_invariant_under_the_step() {
        for r in [3e-5, 1e-3, 0.05, 0.7, 4.0] {
            let q = SecondOrder::new(r);
            // P' = Φ P Φᵀ + L Lᵀ with P = [[1/2, 1/4], [1/4, 1/4]].
            let (p11, p12, p22) = (0.5, 0.25, 0.25);
            let (f11, f21, f22) = (q.a, q.ar, q.a);
            let n11 = f11 * f11 * p11 + q.l11 * q.l11;
            let n12 = f11 * (f21 * p11 + f22 * p12) + q.l11 * q.l21;
            let n22 = f21 * f21 * p11
                + 2.0 * f21 * f22 * p12
                + f22 * f22 * p22
                + q.l21 * q.l21
                + q.l22 * q.l22;
            assert!((n11 - p11).abs() < 1e-12, "{r}: {n11}");
            assert!((n12 - p12).abs() < 1e-12, "{r}: {n12}");
            assert!((n22 - p22).abs() < 1e-12, "{r}: {n22}");
            let u = FirstOrder::new(r);
            assert!((u.a * u.a + u.b * u.b - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn the_output_of_the_cascade_has_unit_variance() {
        // Var(√3 z₁ + (1 − √3) z₂) under [[1/2, 1/4], [1/4, 1/4]].
        let (a, b) = (SQRT_3, 1.0 - SQRT_3);
        let var = a * a * 0.5 + 2.0 * a * b * 0.25 + b * b * 0.25;
        assert!((var - 1.0).abs() < 1e-12, "{var}");
    }
}
