//! The wind model: ArduPilot SITL's mean wind (direction, height profile, time constant) and
//! the Dryden turbulence's statistics, reproducibility and step-size independence.

use firedrone_sitl::dynamics::{TURBULENCE_TICK_US, Wind, WindConfig, WindProfile};
use firedrone_sitl::time::SimTime;
use nalgebra::Vector3;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn ms(t: u64) -> SimTime {
    SimTime::from_micros(t * 1000)
}

/// The mean of a fresh `config` (which starts at its configured wind) at `height`.
fn mean_at(config: WindConfig, height: f64) -> Vector3<f64> {
    let mut w = Wind::new(config);
    w.advance(ms(10), height);
    w.mean_ned()
}

fn close(a: Vector3<f64>, b: Vector3<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol
}

// ---------------------------------------------------------------------------------------------
// 1. Mean direction and speed

#[test]
fn mean_wind_blows_away_from_sim_wind_dir_and_dir_z_90_is_an_updraft() {
    let base = WindConfig {
        speed: 8.0,
        time_constant: 0.0,
        ..WindConfig::default()
    };
    // Default SIM_WIND_DIR 180: from the south, so the air moves north. 100 m is above T_ALT.
    let south = mean_at(base, 100.0);
    assert!(close(south, Vector3::new(8.0, 0.0, 0.0), 1e-12), "{south}");
    let east = mean_at(
        WindConfig {
            from_direction: deg(90.0),
            ..base
        },
        100.0,
    );
    assert!(close(east, Vector3::new(0.0, -8.0, 0.0), 1e-12), "{east}");
    let north_east = mean_at(
        WindConfig {
            from_direction: deg(45.0),
            ..base
        },
        100.0,
    );
    let c = 8.0 / 2f64.sqrt();
    assert!(
        close(north_east, Vector3::new(-c, -c, 0.0), 1e-12),
        "{north_east}"
    );
    let up = mean_at(
        WindConfig {
            vertical_angle: deg(90.0),
            ..base
        },
        100.0,
    );
    assert!(close(up, Vector3::new(0.0, 0.0, -8.0), 1e-12), "{up}");
    let tilted = mean_at(
        WindConfig {
            vertical_angle: deg(30.0),
            ..base
        },
        100.0,
    );
    assert!(
        close(
            tilted,
            Vector3::new(8.0 * deg(30.0).cos(), 0.0, -4.0),
            1e-12
        ),
        "{tilted}"
    );
    // No turbulence configured: the velocity is the mean.
    let mut w = Wind::new(base);
    w.advance(ms(10), 100.0);
    assert_eq!(w.velocity_ned(), w.mean_ned());
}

// ---------------------------------------------------------------------------------------------
// 2. Height profiles (ArduPilot libraries/AP_HAL_SITL/SITL_State.cpp, _simulator_servos)

#[test]
fn sim_wind_t_maps_to_the_profiles() {
    assert_eq!(
        WindProfile::from_ardupilot(0.0),
        Some(WindProfile::SquareLaw)
    );
    assert_eq!(WindProfile::from_ardupilot(1.0), Some(WindProfile::Uniform));
    assert_eq!(WindProfile::from_ardupilot(2.0), Some(WindProfile::Linear));
    assert_eq!(WindProfile::from_ardupilot(3.0), None);
    assert_eq!(WindProfile::from_ardupilot(0.5), None);
    assert_eq!(WindProfile::from_ardupilot(-1.0), None);
    assert_eq!(WindConfig::default().profile, WindProfile::SquareLaw);
}

#[test]
fn height_profiles_follow_arducopter_sitl() {
    let base = WindConfig {
        speed: 8.0,
        time_constant: 0.0,
        ..WindConfig::default()
    };
    let speed = |profile, height: f64| mean_at(WindConfig { profile, ..base }, height).norm();
    // Square law: √(h/T_ALT) below T_ALT (60 m), so half the speed at a quarter of it.
    assert!((speed(WindProfile::SquareLaw, 15.0) - 4.0).abs() < 1e-12);
    assert!((speed(WindProfile::SquareLaw, 30.0) - 8.0 * 0.5f64.sqrt()).abs() < 1e-12);
    assert_eq!(speed(WindProfile::SquareLaw, 0.0), 0.0);
    assert_eq!(
        speed(WindProfile::SquareLaw, -3.0),
        0.0,
        "height clamps at 0"
    );
    assert!((speed(WindProfile::SquareLaw, 60.0) - 8.0).abs() < 1e-12);
    assert!((speed(WindProfile::SquareLaw, 300.0) - 8.0).abs() < 1e-12);
    // Uniform: full speed everywhere.
    assert!((speed(WindProfile::Uniform, 1.0) - 8.0).abs() < 1e-12);
    assert!((speed(WindProfile::Uniform, 0.0) - 8.0).abs() < 1e-12);
    // Linear: speed + (h − T_ALT)·T_COEF, floored at 0: weaker below 60 m, stronger above.
    assert!((speed(WindProfile::Linear, 10.0) - 7.5).abs() < 1e-12);
    assert!((speed(WindProfile::Linear, 60.0) - 8.0).abs() < 1e-12);
    assert!((speed(WindProfile::Linear, 160.0) - 9.0).abs() < 1e-12);
    let weak = |speed: f64, height: f64, coef: f64| {
        mean_at(
            WindConfig {
                speed,
                profile: WindProfile::Linear,
                profile_coef: coef,
                ..base
            },
            height,
        )
        .norm()
    };
    assert_eq!(weak(0.3, 0.0, 0.01), 0.0, "never negative");
    assert!(
        (weak(0.0, 160.0, 0.01) - 1.0).abs() < 1e-12,
        "acts with zero speed too"
    );
    assert!((weak(8.0, 10.0, 0.05) - 5.5).abs() < 1e-12);
    // The profile changes the speed, not the direction.
    let m = mean_at(
        WindConfig {
            from_direction: deg(90.0),
            ..base
        },
        15.0,
    );
    assert!(close(m, Vector3::new(0.0, -4.0, 0.0), 1e-12), "{m}");
}

// ---------------------------------------------------------------------------------------------
// 3. The time constant

#[test]
fn a_step_in_speed_takes_effect_over_sim_wind_tc() {
    let calm = WindConfig {
        speed: 0.0,
        time_constant: 5.0,
        profile: WindProfile::Uniform,
        ..WindConfig::default()
    };
    let mut w = Wind::new(calm);
    for t in 0..=2000 {
        w.advance(ms(t), 30.0);
    }
    assert_eq!(w.mean_ned(), Vector3::zeros());
    // At t0 = 2 s the speed steps to 8 m/s.
    w.set_config(WindConfig { speed: 8.0, ..calm });
    let at = |t: u64, w: &mut Wind| {
        w.advance(ms(t), 30.0);
        w.mean_ned()
    };
    let mut m1 = Vector3::zeros();
    for t in 2001..=3000 {
        m1 = at(t, &mut w);
    }
    let mut m5 = Vector3::zeros();
    for t in 3001..=7000 {
        m5 = at(t, &mut w);
    }
    let expect_1 = 8.0 * (1.0 - (-0.2f64).exp());
    let expect_5 = 8.0 * (1.0 - (-1.0f64).exp());
    println!(
        "TC 5 s: mean after 1 s {:.4} (expect {expect_1:.4}), after 5 s {:.4} (expect {expect_5:.4})",
        m1.norm(),
        m5.norm()
    );
    assert!((m1.norm() - expect_1).abs() < 0.02 * expect_1, "{m1}");
    assert!((m5.norm() - expect_5).abs() < 0.02 * expect_5, "{m5}");
    assert!(
        m5.x > 0.0 && m5.y.abs() < 1e-12,
        "blows north throughout: {m5}"
    );
    // And it settles.
    for t in 7001..=60_000 {
        w.advance(ms(t), 30.0);
    }
    assert!((w.mean_ned().norm() - 8.0).abs() < 1e-3);

    // TC 0: at once, before the next tick.
    let mut now = Wind::new(WindConfig {
        time_constant: 0.0,
        ..calm
    });
    now.advance(ms(1000), 30.0);
    now.set_config(WindConfig {
        speed: 8.0,
        time_constant: 0.0,
        ..calm
    });
    assert!(close(now.mean_ned(), Vector3::new(8.0, 0.0, 0.0), 1e-12));
}

#[test]
fn a_change_of_direction_turns_the_short_way_over_sim_wind_tc() {
    let from_350 = WindConfig {
        speed: 8.0,
        from_direction: deg(350.0),
        time_constant: 5.0,
        profile: WindProfile::Uniform,
        ..WindConfig::default()
    };
    let mut w = Wind::new(from_350);
    w.advance(ms(0), 30.0);
    w.set_config(WindConfig {
        from_direction: deg(10.0),
        ..from_350
    });
    for t in 1..=5000 {
        w.advance(ms(t), 30.0);
    }
    // The air moves toward from + 180°; its heading after one TC: 170° + 20°·(1 − e⁻¹).
    let m = w.mean_ned();
    let to = m.y.atan2(m.x).to_degrees().rem_euclid(360.0);
    let expect = 170.0 + 20.0 * (1.0 - (-1.0f64).exp());
    assert!((to - expect).abs() < 0.2, "{to} vs {expect}");
    assert!(
        (m.norm() - 8.0).abs() < 1e-9,
        "the speed holds while turning"
    );
}

// ---------------------------------------------------------------------------------------------
// 4. Turbulence statistics

/// MIL-F-8785C low-altitude values at `height_m` (h in ft, floored at 10 ft): (L_u m, L_w m,
/// σ_u/σ_w).
fn dryden_expected(height_m: f64) -> (f64, f64, f64) {
    let h_ft = (height_m / 0.3048).max(10.0);
    let k = 0.177 + 0.000823 * h_ft;
    (
        h_ft / k.powf(1.2) * 0.3048,
        h_ft * 0.3048,
        1.0 / k.powf(0.4),
    )
}

/// Mean-removed standard deviation from running sums.
#[derive(Default)]
struct Moments {
    n: f64,
    sum: f64,
    sum_sq: f64,
}

impl Moments {
    fn push(&mut self, x: f64) {
        self.n += 1.0;
        self.sum += x;
        self.sum_sq += x * x;
    }

    fn std_dev(&self) -> f64 {
        let m = self.sum / self.n;
        (self.sum_sq / self.n - m * m).sqrt()
    }
}

/// The first lag (s) at which the sample autocorrelation of `x` (sampled every `dt` s) falls
/// below 1/e, interpolated log-linearly between the two lags around the crossing.
fn one_over_e_time(x: &[f64], dt: f64) -> f64 {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = x.iter().map(|v| v - m).collect();
    let r0 = d.iter().map(|v| v * v).sum::<f64>();
    let rho = |k: usize| {
        d[..n - k]
            .iter()
            .zip(&d[k..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / r0
    };
    let target = (-1.0f64).exp();
    let mut prev: f64 = 1.0;
    for k in 1..n / 2 {
        let r = rho(k);
        if r < target {
            let f = (prev.ln() - target.ln()) / (prev.ln() - r.max(1e-9).ln());
            return (k as f64 - 1.0 + f) * dt;
        }
        prev = r;
    }
    panic!("no 1/e crossing");
}

/// The x where Dryden's lateral/vertical autocorrelation e^{−x}(1 − x/2) equals 1/e.
fn lateral_one_over_e() -> f64 {
    let f = |x: f64| (-x).exp() * (1.0 - x / 2.0) - (-1.0f64).exp();
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    lo
}

/// Hovers `hours` at `height` m in a uniform mean wind of `speed` m/s from the south and checks
/// the σ's of u, v, w and the 1/e times of w and (if `check_tau_u`) u against Dryden's.
fn turbulence_statistics(
    sigma_w: f64,
    seed: u64,
    hours: u64,
    height: f64,
    speed: f64,
    check_tau_u: bool,
) {
    let config = WindConfig {
        speed,
        turbulence: sigma_w,
        profile: WindProfile::Uniform,
        seed,
        ..WindConfig::default()
    };
    let mut w = Wind::new(config);
    let n = hours * 3600 * 1_000_000 / TURBULENCE_TICK_US;
    let (mut u, mut v, mut z) = (Moments::default(), Moments::default(), Moments::default());
    // u sampled every 0.5 s (its correlation time is ~20 s), w every 0.05 s (~2.5 s).
    let (mut u_slow, mut w_fast) = (Vec::new(), Vec::new());
    for k in 1..=n {
        w.advance(SimTime::from_micros(k * TURBULENCE_TICK_US), height);
        // From the south: u (along the mean) is north, v (to its right) east, w down.
        let t = w.velocity_ned() - w.mean_ned();
        u.push(t.x);
        v.push(t.y);
        z.push(t.z);
        if k % 50 == 0 {
            u_slow.push(t.x);
        }
        if k % 5 == 0 {
            w_fast.push(t.z);
        }
    }
    let (l_u, l_w, ratio) = dryden_expected(height);
    // The airspeed in the filters is the mean wind, floored at 1 m/s.
    let v_air = speed.max(1.0);
    let (su, sv, sw) = (u.std_dev(), v.std_dev(), z.std_dev());
    let (su_e, sw_e) = (sigma_w * ratio, sigma_w);
    let tau_u = one_over_e_time(&u_slow, 0.5);
    let tau_w = one_over_e_time(&w_fast, 0.05);
    let (tau_u_e, tau_w_e) = (l_u / v_air, lateral_one_over_e() * l_w / v_air);
    println!(
        "SIM_WIND_TURB {sigma_w}, seed {seed}, {hours} h at {height} m in {speed} m/s: \
         σu {su:.4} (Dryden {su_e:.4}, {:+.1} %), σv {sv:.4} ({:+.1} %), σw {sw:.4} (Dryden {sw_e:.4}, {:+.1} %); \
         u 1/e time {tau_u:.3} s (L_u/V {tau_u_e:.3} s, {:+.1} %), w 1/e time {tau_w:.3} s (0.625·L_w/V {tau_w_e:.3} s, {:+.1} %)",
        100.0 * (su / su_e - 1.0),
        100.0 * (sv / su_e - 1.0),
        100.0 * (sw / sw_e - 1.0),
        100.0 * (tau_u / tau_u_e - 1.0),
        100.0 * (tau_w / tau_w_e - 1.0),
    );
    assert!((su / su_e - 1.0).abs() < 0.10, "σu {su} vs {su_e}");
    assert!((sv / su_e - 1.0).abs() < 0.10, "σv {sv} vs {su_e}");
    assert!((sw / sw_e - 1.0).abs() < 0.10, "σw {sw} vs {sw_e}");
    if check_tau_u {
        assert!(
            (tau_u / tau_u_e - 1.0).abs() < 0.10,
            "τu {tau_u} vs {tau_u_e}"
        );
    }
    assert!(
        (tau_w / tau_w_e - 1.0).abs() < 0.10,
        "τw {tau_w} vs {tau_w_e}"
    );
}

#[test]
fn turbulence_has_the_dryden_intensities_and_correlation_times() {
    // 20 h each: the 1/e time of a 20 s process is a noisy statistic (about 3.7 % standard
    // deviation over 12 h, 9 % over 2 h, measured across seeds), so the run is long enough for
    // the 10 % tolerance to sit several standard deviations out.
    turbulence_statistics(1.0, 1, 20, 32.0, 8.0, true);
    turbulence_statistics(2.0, 2, 20, 32.0, 8.0, true);
}

#[test]
fn near_the_ground_in_calm_air_the_floors_hold() {
    // 1 m is below the 10 ft floor of the scale-length formulas, and calm air is below the
    // 1 m/s airspeed floor: L_w = 10 ft, σ_u = σ_w / (0.177 + 0.00823)^0.4 ≈ 1.96 σ_w, and the
    // w 1/e time is 0.625 · 3.05 m / 1 m/s. (u's time, 23 s, would need a longer run.)
    turbulence_statistics(1.0, 3, 4, 1.0, 0.0, false);
}

// ---------------------------------------------------------------------------------------------
// 5. Reproducibility and step-size independence

fn gusty(seed: u64) -> WindConfig {
    WindConfig {
        speed: 8.0,
        from_direction: deg(120.0),
        turbulence: 1.5,
        seed,
        ..WindConfig::default()
    }
}

/// The velocity every 10 ms for 60 s, climbing from 5 m at 0.5 m/s, calling advance every 1 ms.
fn run(config: WindConfig) -> Vec<Vector3<f64>> {
    let mut w = Wind::new(config);
    let mut out = Vec::new();
    for t in 0..=60_000u64 {
        w.advance(ms(t), 5.0 + 0.0005 * t as f64);
        if t % 10 == 0 {
            out.push(w.velocity_ned());
        }
    }
    out
}

#[test]
fn the_same_seed_gives_the_same_wind_and_another_seed_another() {
    let a = run(gusty(7));
    let b = run(gusty(7));
    let c = run(gusty(8));
    assert_eq!(a, b);
    assert_ne!(a, c);
    let differing = a.iter().zip(&c).filter(|(x, y)| x != y).count();
    assert!(differing > a.len() * 9 / 10, "{differing} of {}", a.len());
    // The turbulence is really there: not the mean alone.
    let mut w = Wind::new(gusty(7));
    w.advance(ms(30_000), 20.0);
    assert!((w.velocity_ned() - w.mean_ned()).norm() > 1e-3);
}

/// Runs to 40 s calling advance every `step_ms`, at a constant height, with a parameter change
/// at 10 s (speed, direction and seed) and another at 20 s (TC 0), returning the velocity at
/// every multiple of `compare_ms`.
fn stepped(step_ms: u64, compare_ms: u64) -> Vec<(u64, Vector3<f64>)> {
    let mut w = Wind::new(gusty(3));
    let mut out = Vec::new();
    let mut t = 0;
    while t <= 40_000 {
        w.advance(ms(t), 25.0);
        if t == 10_000 {
            w.set_config(WindConfig {
                speed: 11.0,
                from_direction: deg(200.0),
                seed: 4,
                ..gusty(3)
            });
        }
        if t == 20_000 {
            w.set_config(WindConfig {
                time_constant: 0.0,
                turbulence: 2.5,
                ..*w.config()
            });
        }
        if t % compare_ms == 0 {
            out.push((t, w.velocity_ned()));
        }
        t += step_ms;
    }
    out
}

#[test]
fn the_wind_does_not_depend_on_the_step_of_the_caller() {
    let fine = stepped(1, 20);
    let coarse = stepped(4, 20);
    assert_eq!(fine.len(), 2001);
    assert_eq!(fine, coarse);
    // Steps longer than a tick (several ticks per call) too.
    let fine50 = stepped(1, 50);
    let jumpy = stepped(50, 50);
    assert_eq!(fine50, jumpy);
    // Between ticks the turbulence holds: calls at 41..49 ms see the turbulence of 40 ms.
    let mut w = Wind::new(gusty(3));
    w.advance(ms(40), 25.0);
    let at_40 = w.turbulence_ned();
    for t in 41..50 {
        w.advance(ms(t), 25.0);
        assert_eq!(w.turbulence_ned(), at_40);
    }
    w.advance(ms(50), 25.0);
    assert_ne!(w.turbulence_ned(), at_40);
}

// ---------------------------------------------------------------------------------------------
// 6. No turbulence

#[test]
fn zero_turbulence_is_exactly_the_mean() {
    let calm_turb = WindConfig {
        turbulence: 0.0,
        ..gusty(5)
    };
    let mut w = Wind::new(calm_turb);
    for t in 0..=20_000u64 {
        let h = 3.0 + 0.004 * t as f64;
        w.advance(ms(t), h);
        assert_eq!(w.velocity_ned(), w.mean_ned());
        assert_eq!(w.turbulence_ned(), Vector3::zeros());
    }
    assert!(w.mean_ned().norm() > 7.0);
    // Switched off mid-flight: exactly the mean at once, not at the next tick.
    let mut g = Wind::new(gusty(5));
    g.advance(ms(5_005), 40.0);
    assert_ne!(g.velocity_ned(), g.mean_ned());
    g.set_config(calm_turb);
    assert_eq!(g.velocity_ned(), g.mean_ned());
    g.advance(ms(9_000), 40.0);
    assert_eq!(g.velocity_ned(), g.mean_ned());
    // And back on: turbulence again, finite.
    g.set_config(gusty(5));
    g.advance(ms(9_100), 40.0);
    let t = g.velocity_ned() - g.mean_ned();
    assert!(t.norm() > 0.0 && t.iter().all(|c| c.is_finite()));
}

#[test]
fn extreme_inputs_give_finite_wind() {
    for (speed, height, alt, tc) in [
        (0.0, 0.0, 60.0, 5.0),
        (30.0, 0.0, 0.0, 0.0),
        (30.0, f64::NAN, 60.0, 0.0),
        (0.0, 5000.0, 60.0, -1.0),
        (50.0, 1e-9, 1e-12, 1e-9),
    ] {
        let mut w = Wind::new(WindConfig {
            speed,
            turbulence: 3.0,
            profile_alt: alt,
            time_constant: tc,
            ..WindConfig::default()
        });
        for t in (0..=5_000u64).step_by(7) {
            w.advance(ms(t), height);
            let v = w.velocity_ned();
            assert!(
                v.iter().all(|c| c.is_finite()),
                "{speed} {height} {alt} {tc}: {v}"
            );
        }
    }
}
