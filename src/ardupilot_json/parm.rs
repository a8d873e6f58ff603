//! ArduCopter's parameters for the vehicle of a parameter set (the paper's by default), each
//! with the arithmetic it comes from: what `params/ardupilot/firedrone.parm` holds, and what a
//! test checks that file against, so that it cannot drift from `params/firedrone.toml`.
//!
//! The model ArduCopter flies on (AP_MotorsMulticopter, AP_MotorsMatrix, AC_AttitudeControl):
//! a thrust demand t ∈ [0, 1] per motor is linearised with MOT_THST_EXPO e, t = (1 − e) a + e a²,
//! into a throttle ratio a, output at MOT_SPIN_MIN + (MOT_SPIN_MAX − MOT_SPIN_MIN) a of the ESC
//! range; the rate controllers' outputs (roll, pitch, yaw ∈ [−1, 1]) add ±0.5 of themselves to
//! each motor's t (QUAD/X's factors, normalised to 0.5). The plant (`servos.rs`): the ESC
//! fraction x holds ω = x ω_max, and a rotor pushes c_t ω².

use crate::params::VehicleConfig;

/// ArduCopter's MOT_SPIN_MAX default: the top 5 % of the ESC range stays out of the model.
const SPIN_MAX: f64 = 0.95;
/// Each motor's share of a roll, pitch or yaw output in ArduCopter's QUAD/X mixer.
const MIXER_FACTOR: f64 = 0.5;
/// Angle loops run at this fraction of their rate loop's crossover.
const ANGLE_TO_RATE_BANDWIDTH: f64 = 0.25;
/// Roll and pitch command shaping may use this share of the authority left at hover.
const ACCEL_SHARE_ROLL_PITCH: f64 = 0.5;
/// ArduCopter's ATC_ACCEL_R_MAX and ATC_ACCEL_P_MAX default, cdeg/s².
const ACCEL_DEFAULT_CDEG: f64 = 110_000.0;
/// The yaw rate loop's crossover, rad/s: the published c_q leaves so little yaw authority that
/// a faster loop would do nothing but saturate.
const YAW_CROSSOVER: f64 = 1.0;
/// The gyro and accelerometer filters sit this many times above the motor pole.
const FILTER_TO_MOTOR_POLE: f64 = 4.0;

/// One parameter line: its value, how many decimals it is written with, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ParmEntry {
    pub name: &'static str,
    pub value: f64,
    pub decimals: usize,
    pub source: String,
}

/// x rounded to `decimals` places, as the file writes it.
fn rounded(x: f64, decimals: usize) -> f64 {
    let scale = 10f64.powi(decimals as i32);
    (x * scale).round() / scale
}

/// The least-squares MOT_THST_EXPO for the plant's thrust over ArduCopter's throttle ratio a:
/// T(a) = ((s0 + (s1 − s0) a)/s1)² = (r + (1 − r) a)², r = s0/s1, against (1 − e) a + e a² on
/// [0, 1]. With g = a² − a: e = ∫(T − a) g da / ∫g² da = 30 (−r²/6 − (2r(1−r) − 1)/12 − (1−r)²/20).
pub fn fitted_thrust_expo(spin_min: f64, spin_max: f64) -> f64 {
    let r = spin_min / spin_max;
    30.0 * (-r * r / 6.0 - (2.0 * r * (1.0 - r) - 1.0) / 12.0 - (1.0 - r).powi(2) / 20.0)
}

/// ArduCopter's thrust for throttle ratio `a` with MOT_THST_EXPO `expo` (fraction of the
/// thrust at MOT_SPIN_MAX).
pub fn modelled_thrust(expo: f64, a: f64) -> f64 {
    (1.0 - expo) * a + expo * a * a
}

/// The numbers several parameters share.
struct Derivation {
    omega_max: f64,
    tau: f64,
    x_hover: f64,
    spin_min: f64,
    expo: f64,
    a_hover: f64,
    t_hover: f64,
    /// N of one rotor's thrust per unit of ArduCopter's thrust demand, at hover.
    slope: f64,
    /// Angular acceleration per unit rate-controller output, rad/s².
    b_roll: f64,
    b_pitch: f64,
    b_yaw: f64,
    crossover: f64,
    /// Rate-controller output that first saturates a motor at hover.
    headroom: f64,
    gyro_filter_hz: f64,
}

impl Derivation {
    fn of(c: &VehicleConfig) -> Self {
        let af = &c.airframe;
        let omega_max = af.omega_max;
        let x_hover = af.hover_omega(c.environment.gravity) / omega_max;
        let spin_min = rounded(c.control.limits.omega_min / omega_max, 3);
        let expo = rounded(fitted_thrust_expo(spin_min, SPIN_MAX), 3);
        let a_hover = (x_hover - spin_min) / (SPIN_MAX - spin_min);
        let t_hover = modelled_thrust(expo, a_hover);
        let thrust_per_a = af.thrust_coefficient * omega_max.powi(2) * 2.0 * x_hover;
        let slope = thrust_per_a * (SPIN_MAX - spin_min) / ((1.0 - expo) + 2.0 * expo * a_hover);
        let per_output = 4.0 * MIXER_FACTOR * slope;
        let arm = af.motors[0].position_frd;
        let inertia = af.inertia.diagonal();
        let tau = af.motor_time_constant;
        Self {
            omega_max,
            tau,
            x_hover,
            spin_min,
            expo,
            a_hover,
            t_hover,
            slope,
            b_roll: per_output * arm.y.abs() / inertia.x,
            b_pitch: per_output * arm.x.abs() / inertia.y,
            b_yaw: per_output * (af.torque_coefficient / af.thrust_coefficient) / inertia.z,
            crossover: 1.0 / (2.0 * tau),
            headroom: t_hover.min(1.0 - t_hover) / MIXER_FACTOR,
            gyro_filter_hz: (FILTER_TO_MOTOR_POLE / (2.0 * std::f64::consts::PI * tau)).round(),
        }
    }
}

fn entry(name: &'static str, value: f64, decimals: usize, source: String) -> ParmEntry {
    ParmEntry {
        name,
        value: rounded(value, decimals),
        decimals,
        source,
    }
}

/// Every parameter, in file order.
pub fn derive(c: &VehicleConfig) -> Vec<ParmEntry> {
    let d = Derivation::of(c);
    let mut out = frame_and_motors(c, &d);
    out.extend(rate_loops(&d));
    out.extend(shaping_and_filters(c, &d));
    out.extend(envelope_and_outputs(c));
    out
}

fn frame_and_motors(c: &VehicleConfig, d: &Derivation) -> Vec<ParmEntry> {
    let l = &c.control.limits;
    let af = &c.airframe;
    let spin_arm = l.omega_spin_armed / d.omega_max;
    let omega_hover = d.x_hover * d.omega_max;
    vec![
        entry(
            "FRAME_CLASS",
            1.0,
            0,
            "Quad: the paper's four rotors".into(),
        ),
        entry(
            "FRAME_TYPE",
            1.0,
            0,
            "X: outputs 1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW \
             are the paper's rotors 1, 3, 2, 4 with eq 7's spins (frames.rs)"
                .into(),
        ),
        entry("MOT_PWM_TYPE", 0.0, 0, "normal PWM ESCs".into()),
        entry(
            "MOT_PWM_MIN",
            1000.0,
            0,
            "the physics' ESC stops its rotor at 1000 us".into(),
        ),
        entry(
            "MOT_PWM_MAX",
            2000.0,
            0,
            format!(
                "the physics' ESC gives omega_max = {:.0} rad/s at 2000 us, linear between",
                d.omega_max
            ),
        ),
        entry(
            "MOT_SPIN_ARM",
            spin_arm,
            3,
            format!(
                "limits.omega_spin_armed_radps / omega_max = {:.1} / {:.1} = {spin_arm:.4}",
                l.omega_spin_armed, d.omega_max
            ),
        ),
        entry(
            "MOT_SPIN_MIN",
            d.spin_min,
            3,
            format!(
                "limits.omega_min_radps / omega_max = {:.1} / {:.1} = {:.4}",
                l.omega_min,
                d.omega_max,
                l.omega_min / d.omega_max
            ),
        ),
        entry(
            "MOT_SPIN_MAX",
            SPIN_MAX,
            2,
            "ArduCopter's default; the thrust model ends at 0.95 of the ESC range".into(),
        ),
        entry(
            "MOT_THST_EXPO",
            d.expo,
            3,
            format!(
                "least squares of (1-e)a + e a^2 to the plant's ((s0 + (s1-s0)a)/s1)^2 \
                 (thrust c_t w^2, w linear in PWM), s0 = MOT_SPIN_MIN, s1 = MOT_SPIN_MAX, \
                 r = s0/s1 = {r:.4}: e = 30(-r^2/6 - (2r(1-r)-1)/12 - (1-r)^2/20) = {e:.4}",
                r = d.spin_min / SPIN_MAX,
                e = fitted_thrust_expo(d.spin_min, SPIN_MAX)
            ),
        ),
        entry(
            "MOT_THST_HOVER",
            d.t_hover,
            3,
            format!(
                "hover w_h = sqrt(m g / 4 c_t) = sqrt({:.2} * {:.5} / (4 * {:.3e})) = {omega_hover:.2} \
                 rad/s, x_h = w_h / omega_max = {:.4}, a_h = (x_h - s0)/(s1 - s0) = {:.4}, \
                 (1-e)a_h + e a_h^2 = {:.4}",
                af.mass,
                c.environment.gravity,
                af.thrust_coefficient,
                d.x_hover,
                d.a_hover,
                d.t_hover
            ),
        ),
        entry(
            "MOT_BAT_VOLT_MAX",
            0.0,
            0,
            "no voltage compensation: the physics' thrust does not sag with the battery".into(),
        ),
    ]
}

fn rate_loops(d: &Derivation) -> Vec<ParmEntry> {
    let why_b = |axis: &str, b: f64, lever: &str| {
        format!(
            "{axis} authority b = 4 * 0.5 * k * {lever} = {b:.4} rad/s^2 per unit output, \
             k = dF/dt at hover = 2 c_t omega_max^2 x_h (s1-s0) / ((1-e) + 2e a_h) = {:.2} N",
            d.slope
        )
    };
    let (wc, tau) = (d.crossover, d.tau);
    let mut out = Vec::new();
    for (axis, prefix_p, prefix_i, prefix_d, b, lever) in [
        (
            "roll",
            "ATC_RAT_RLL_P",
            "ATC_RAT_RLL_I",
            "ATC_RAT_RLL_D",
            d.b_roll,
            "l_y / Ixx",
        ),
        (
            "pitch",
            "ATC_RAT_PIT_P",
            "ATC_RAT_PIT_I",
            "ATC_RAT_PIT_D",
            d.b_pitch,
            "l_x / Iyy",
        ),
    ] {
        let p = wc / b;
        out.push(entry(
            prefix_p,
            p,
            4,
            format!(
                "crossover w_c = 1/(2 tau_m) = 1/(2 * {tau}) = {wc:.2} rad/s over the {}: \
                 w_c / b = {p:.4}",
                why_b(axis, b, lever)
            ),
        ));
        out.push(entry(
            prefix_i,
            p,
            4,
            "= P, ArduCopter's convention: the integrator's zero at 1 rad/s, far below w_c".into(),
        ));
        out.push(entry(
            prefix_d,
            p * tau,
            5,
            format!("P * tau_m = {p:.4} * {tau}: the derivative's zero on the motor pole 1/tau_m"),
        ));
    }
    let p_yaw = YAW_CROSSOVER / d.b_yaw;
    out.push(entry(
        "ATC_RAT_YAW_P",
        p_yaw,
        2,
        format!(
            "crossover {YAW_CROSSOVER} rad/s over the {}: 1 / b = {p_yaw:.2} (the published c_q \
             leaves almost no yaw authority; a faster loop would only saturate)",
            why_b("yaw", d.b_yaw, "(c_q/c_t) / Izz")
        ),
    ));
    out.push(entry(
        "ATC_RAT_YAW_I",
        p_yaw / 10.0,
        3,
        "P / 10, ArduCopter's yaw ratio (0.018 : 0.18)".into(),
    ));
    out.push(entry(
        "ATC_RAT_YAW_D",
        0.0,
        0,
        "none: yaw has no lag worth leading".into(),
    ));
    for (name, wc_axis) in [
        ("ATC_ANG_RLL_P", wc),
        ("ATC_ANG_PIT_P", wc),
        ("ATC_ANG_YAW_P", YAW_CROSSOVER),
    ] {
        out.push(entry(
            name,
            ANGLE_TO_RATE_BANDWIDTH * wc_axis,
            3,
            format!("a quarter of its rate loop's crossover: {wc_axis:.2} / 4"),
        ));
    }
    out
}

fn shaping_and_filters(c: &VehicleConfig, d: &Derivation) -> Vec<ParmEntry> {
    let cdeg = |rad_s2: f64| rad_s2.to_degrees() * 100.0;
    let accel = |b: f64| ACCEL_SHARE_ROLL_PITCH * b * d.headroom;
    let share = c.control.limits.yaw_accel_share;
    let yaw_accel = share * d.b_yaw * d.headroom;
    let turn_rate = (yaw_accel * std::f64::consts::FRAC_PI_2)
        .sqrt()
        .to_degrees();
    let headroom = format!(
        "at hover t_h = {:.3}, the first motor saturates at an output of min(t_h, 1-t_h) / 0.5 \
         = {:.3}",
        d.t_hover, d.headroom
    );
    let mut out = Vec::new();
    for (name, b) in [
        ("ATC_ACCEL_R_MAX", d.b_roll),
        ("ATC_ACCEL_P_MAX", d.b_pitch),
    ] {
        let half = cdeg(accel(b));
        out.push(entry(
            name,
            half.min(ACCEL_DEFAULT_CDEG),
            0,
            format!(
                "{headroom}; half of b * that = {half:.0} cdeg/s^2, capped at ArduCopter's \
                 default {ACCEL_DEFAULT_CDEG:.0}"
            ),
        ));
    }
    out.push(entry(
        "ATC_ACCEL_Y_MAX",
        cdeg(yaw_accel),
        0,
        format!(
            "{headroom}; limits.yaw_accel_share {share} * b_yaw * that = {yaw_accel:.5} rad/s^2 \
             = {:.1} cdeg/s^2",
            cdeg(yaw_accel)
        ),
    ));
    out.push(entry(
        "ATC_RATE_Y_MAX",
        turn_rate,
        1,
        format!("the peak rate of a 90 deg turn at ATC_ACCEL_Y_MAX: sqrt(alpha pi/2) = {turn_rate:.2} deg/s"),
    ));
    let f = d.gyro_filter_hz;
    let motor_pole = 1.0 / (2.0 * std::f64::consts::PI * d.tau);
    let pole = format!(
        "{FILTER_TO_MOTOR_POLE} x the motor pole 1/(2 pi tau_m) = {FILTER_TO_MOTOR_POLE} x \
         {motor_pole:.2} Hz = {:.1} Hz, rounded: it passes all the rotors can act on",
        FILTER_TO_MOTOR_POLE * motor_pole
    );
    out.push(entry("INS_GYRO_FILTER", f, 0, pole.clone()));
    out.push(entry("INS_ACCEL_FILTER", f, 0, pole));
    for name in [
        "ATC_RAT_RLL_FLTT",
        "ATC_RAT_RLL_FLTD",
        "ATC_RAT_PIT_FLTT",
        "ATC_RAT_PIT_FLTD",
        "ATC_RAT_YAW_FLTT",
    ] {
        out.push(entry(
            name,
            f / 2.0,
            1,
            "INS_GYRO_FILTER / 2, as ArduPilot's tuning guide sets them".into(),
        ));
    }
    out.push(entry(
        "ATC_RAT_YAW_FLTE",
        2.0,
        0,
        format!("ArduCopter's default, above the yaw crossover ({YAW_CROSSOVER} rad/s)"),
    ));
    out
}

fn envelope_and_outputs(c: &VehicleConfig) -> Vec<ParmEntry> {
    let l = &c.control.limits;
    let af = &c.airframe;
    let thrust = 4.0 * af.thrust_coefficient * (SPIN_MAX * af.omega_max).powi(2);
    let weight = af.mass * c.environment.gravity;
    let cm = |key: &str, v: f64| format!("{key} {v} x 100");
    let mut out = vec![
        entry(
            "ANGLE_MAX",
            l.tilt_max.to_degrees() * 100.0,
            0,
            format!(
                "limits.tilt_max_deg {:.0} x 100; thrust at MOT_SPIN_MAX 4 c_t (0.95 omega_max)^2 = \
                 {thrust:.1} N = {:.2} x weight, 1/cos(tilt) = {:.2} needed",
                l.tilt_max.to_degrees(),
                thrust / weight,
                1.0 / l.tilt_max.cos()
            ),
        ),
        entry("WPNAV_SPEED", l.speed_xy * 100.0, 0, cm("limits.speed_xy_mps", l.speed_xy)),
        entry("WPNAV_SPEED_UP", l.speed_up * 100.0, 0, cm("limits.speed_up_mps", l.speed_up)),
        entry("WPNAV_SPEED_DN", l.speed_down * 100.0, 0, cm("limits.speed_down_mps", l.speed_down)),
        entry("WPNAV_ACCEL", l.accel_xy * 100.0, 0, cm("limits.accel_xy_mps2", l.accel_xy)),
        entry("WPNAV_ACCEL_Z", l.accel_z * 100.0, 0, cm("limits.accel_z_mps2", l.accel_z)),
        entry(
            "WPNAV_RADIUS",
            c.autopilot.wp_radius * 100.0,
            0,
            cm("mission.wp_radius_m", c.autopilot.wp_radius),
        ),
        entry(
            "WP_YAW_BEHAVIOR",
            0.0,
            0,
            "never turn on its own: yaw is so slow that each leg would wait for it; the turn to \
             the window is commanded (CONDITION_YAW)"
                .into(),
        ),
        entry(
            "RNGFND1_TYPE",
            100.0,
            0,
            "SITL: rng_1 of the physics' reply, the facade along the launcher's boresight".into(),
        ),
        entry("RNGFND1_ORIENT", 0.0, 0, "forward, along the launcher".into()),
        entry("RNGFND1_MIN", 0.2, 2, "m, a typical lidar's".into()),
        entry(
            "RNGFND1_MAX",
            50.0,
            0,
            "m, a typical lidar's; with no facade ahead the physics sends 10000 m: out of range high"
                .into(),
        ),
    ];
    out.extend(launcher_outputs());
    out
}

/// The launcher's two outputs pass RC 9 and 10 through, so that a transmitter, DO_SET_SERVO,
/// a mission item or a script drives them (ServoRelayEvents accepts RCIN channels). Both rest
/// at 1000 µs: DO_REPEAT_SERVO returns to SERVOn_TRIM, and on RC failsafe a passthrough output
/// sends RCn_TRIM (SRV_Channel::output_ch).
fn launcher_outputs() -> Vec<ParmEntry> {
    let wires = [
        (
            ["SERVO9_FUNCTION", "SERVO9_MIN", "SERVO9_MAX", "SERVO9_TRIM"],
            ["RC9_MIN", "RC9_MAX", "RC9_TRIM"],
            59.0,
            "RCIN9: the launcher's arming wire (above 1500 us arms)",
        ),
        (
            [
                "SERVO10_FUNCTION",
                "SERVO10_MIN",
                "SERVO10_MAX",
                "SERVO10_TRIM",
            ],
            ["RC10_MIN", "RC10_MAX", "RC10_TRIM"],
            60.0,
            "RCIN10: the trigger (a rising edge above 1800 us fires while armed)",
        ),
    ];
    let full = "the full range";
    let mut out = Vec::new();
    for ([function, min, max, trim], [rc_min, rc_max, rc_trim], passthrough, what) in wires {
        let rows = [
            (
                function,
                passthrough,
                format!("{what}, from RC, DO_SET_SERVO, a mission item or a script"),
            ),
            (min, 1000.0, full.into()),
            (max, 2000.0, full.into()),
            (
                trim,
                1000.0,
                "at rest (launcher safe): where DO_REPEAT_SERVO returns".into(),
            ),
            (rc_min, 1000.0, full.into()),
            (rc_max, 2000.0, full.into()),
            (
                rc_trim,
                1000.0,
                "at rest (launcher safe): what the passthrough sends on RC failsafe".into(),
            ),
        ];
        out.extend(
            rows.into_iter()
                .map(|(name, value, why)| entry(name, value, 0, why)),
        );
    }
    out
}

/// The file: a header, then each parameter after the comment that says where it comes from.
/// One `NAME VALUE` a line, as every loader reads (MAVProxy's takes exactly two words).
pub fn render(entries: &[ParmEntry]) -> String {
    let mut out = String::from(HEADER);
    for e in entries {
        out.push('\n');
        push_comment(&mut out, &e.source);
        out.push_str(&format!("{} {:.*}\n", e.name, e.decimals, e.value));
    }
    out
}

/// `text` as `# ` lines of at most `COMMENT_WIDTH` characters.
fn push_comment(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() > 1 && line.len() + 1 + word.len() > COMMENT_WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

const COMMENT_WIDTH: usize = 96;

const HEADER: &str = "\
# ArduCopter parameters for the firefighting drone of \"The dynamic model of a high-rise
# firefighting drone\" (params/firedrone.toml), flown against `firedrone-sitl physics` through
# ArduPilot's JSON interface. Written by firedrone_sitl::ardupilot_json::parm from the
# parameter set; tests/ardupilot_json.rs checks every value against it (FIREDRONE_WRITE_PARM=1
# cargo test --test ardupilot_json writes it again). Each comment says where the value below it
# comes from. Load it with
#   sim_vehicle.py -v ArduCopter -f JSON --add-param-file=params/ardupilot/firedrone.parm
# or
#   arducopter --model JSON:127.0.0.1 --defaults params/ardupilot/firedrone.parm
";

/// Reads a .parm as MAVProxy does (`crate::params::parm`'s reader): `(NAME, VALUE)` in file
/// order. Errors name the line.
pub fn parse(text: &str) -> Result<Vec<(String, f64)>, String> {
    crate::params::parm::parse(text)
        .map(|lines| lines.into_iter().map(|l| (l.name, l.value)).collect())
        .map_err(|(line, message)| format!("line {line}: {message}"))
}
