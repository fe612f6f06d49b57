//! The emulated motor and link behind one drive, as its encoder sees them: a position
//! loop with a critically damped second-order response to the CSP target, stepped once
//! per process-data cycle with dt = the interpolation period (deterministic, no clock).
//!
//! Dynamics, in encoder counts (x position, v = ẋ velocity, r target, v_ff the velocity
//! offset 0x60B1 as feed-forward):
//!
//! ```text
//! ẍ = ω² (r − x) + 2ζω (v_ff − ẋ),   ω = 2π · f (default f = 40 Hz), ζ = 1
//! ```
//!
//! Within a cycle the target moves linearly from the previous target to the new one (the
//! drive's interpolation), and the equation is integrated by classical Runge-Kutta with
//! ω·h ≤ 0.1 per substep (local error ≈ (ω·h)⁵/120 ≈ 1e-7), so the result is the
//! continuous response.
//!
//! For a target ramp of slope v the position settles to lag the target by
//! `2ζ (v − v_ff) / ω` counts (≈ 7.96 ms of travel without feed-forward, none with
//! v_ff = v); a step settles without overshoot (≈ 99 % after
//! 6.6/ω ≈ 26 ms). The master, reading the inputs one cycle later, sees one more cycle of
//! travel on top.
//!
//! The link has inertia [`INERTIA_KG_M2`] and viscous friction
//! [`VISCOUS_FRICTION_NM_S_PER_RAD`] (no gravity, no torque limit), so the torque the
//! motor produces is `J·a + b·v`, reported per mille of [`RATED_TORQUE_NM`].

use std::f64::consts::TAU;

/// Natural frequency of the position response by default, Hz (`bandwidth=D:HZ` of the
/// `sim:` syntax sets another).
pub const NATURAL_FREQUENCY_HZ: f64 = 40.0;
/// Damping ratio of the position response (critically damped).
pub const DAMPING_RATIO: f64 = 1.0;
/// Inertia of motor and link at the encoder, kg·m².
pub const INERTIA_KG_M2: f64 = 0.05;
/// Viscous friction at the encoder, N·m per rad/s.
pub const VISCOUS_FRICTION_NM_S_PER_RAD: f64 = 0.1;
/// Rated torque (0x6076, and the unit of 0x6077 / 0x60B2 is 1/1000 of it), N·m.
pub const RATED_TORQUE_NM: f64 = 10.0;
/// Encoder resolution, counts per radian (2^20 counts per revolution).
pub const COUNTS_PER_RAD: f64 = 1_048_576.0 / TAU;
/// Largest ω·h of one Runge-Kutta substep.
const MAX_OMEGA_STEP: f64 = 0.1;

/// State of the motor and link. Position and target are kept unwrapped (f64 counts) and
/// reported as wrapping INTEGER32, so a continuously rotating axis crosses ±2^31 counts
/// smoothly on both sides of the bus.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoModel {
    /// Position, counts, unwrapped.
    position: f64,
    /// Velocity, counts/s.
    velocity: f64,
    /// Acceleration at the end of the last cycle, counts/s².
    acceleration: f64,
    /// Target at the start of the cycle, counts, unwrapped.
    previous_target: f64,
    /// Target at the end of the cycle, counts, unwrapped.
    target: f64,
    /// That target as the master sent it (wrapping INTEGER32).
    target_raw: i32,
    /// ω = 2π · the natural frequency, rad/s.
    omega: f64,
}

impl ServoModel {
    /// A motor at rest at `position` counts whose position loop has the natural
    /// frequency `natural_frequency_hz`.
    pub fn new(position: f64, natural_frequency_hz: f64) -> ServoModel {
        ServoModel {
            omega: TAU * natural_frequency_hz,
            position,
            velocity: 0.0,
            acceleration: 0.0,
            previous_target: position,
            target: position,
            target_raw: round_to_i32(position),
        }
    }

    /// The steady-state lag (counts) of the position behind a target ramp of slope
    /// `velocity` (counts/s) with velocity offset `velocity_offset` (counts/s):
    /// `2ζ (velocity − velocity_offset) / ω`. The tests' reference.
    #[cfg(test)]
    pub fn ramp_lag(&self, velocity: f64, velocity_offset: f64) -> f64 {
        2.0 * DAMPING_RATIO * (velocity - velocity_offset) / self.omega
    }

    /// Starts tracking `target_raw` as the target now, taking it as the position nearest
    /// to the motor modulo 2^32 counts; the next [`step`](Self::step) holds it (no
    /// interpolation from an earlier target).
    pub fn engage(&mut self, target_raw: i32) {
        let offset = target_raw.wrapping_sub(self.position_actual());
        self.target = self.position + f64::from(offset);
        self.previous_target = self.target;
        self.target_raw = target_raw;
    }

    /// The next cycle's target, `target_raw` counts (its change from the last target is
    /// taken modulo 2^32); the next [`step`](Self::step) moves the target there
    /// linearly from the last one.
    pub fn retarget(&mut self, target_raw: i32) {
        self.previous_target = self.target;
        self.target += f64::from(target_raw.wrapping_sub(self.target_raw));
        self.target_raw = target_raw;
    }

    /// One cycle of `dt` seconds tracking the target, with `velocity_offset` (counts/s)
    /// as feed-forward.
    pub fn step(&mut self, velocity_offset: f64, dt: f64) {
        let (start, end) = (self.previous_target, self.target);
        let omega = self.omega;
        let substeps = (omega * dt / MAX_OMEGA_STEP).ceil().max(1.0);
        let h = dt / substeps;
        let slope = (end - start) / dt;
        let accel = |t: f64, x: f64, v: f64| {
            let r = start + slope * t;
            omega * omega * (r - x) + 2.0 * DAMPING_RATIO * omega * (velocity_offset - v)
        };
        let (mut x, mut v) = (self.position, self.velocity);
        for i in 0..substeps as u32 {
            let t = f64::from(i) * h;
            let (k1x, k1v) = (v, accel(t, x, v));
            let (k2x, k2v) = (
                v + 0.5 * h * k1v,
                accel(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v),
            );
            let (k3x, k3v) = (
                v + 0.5 * h * k2v,
                accel(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v),
            );
            let (k4x, k4v) = (v + h * k3v, accel(t + h, x + h * k3x, v + h * k3v));
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        self.position = x;
        self.velocity = v;
        self.acceleration = accel(dt, x, v);
        self.previous_target = end;
    }

    /// The holding brake: the motor stops where it is (velocity and torque 0).
    pub fn brake(&mut self) {
        self.velocity = 0.0;
        self.acceleration = 0.0;
    }

    /// Position actual value (0x6064), counts, wrapping.
    pub fn position_actual(&self) -> i32 {
        round_to_i32(self.position)
    }

    /// Velocity actual value (0x606C), counts/s (saturating).
    pub fn velocity_actual(&self) -> i32 {
        self.velocity.round() as i32
    }

    /// Torque actual value (0x6077), per mille of the rated torque (saturating): the
    /// torque `J·a + b·v` that moves the link, plus `torque_offset` (0x60B2, per mille),
    /// which the master sends to hold a load this model does not have, so it shows in
    /// the torque but does not move the link.
    pub fn torque_actual(&self, torque_offset: i16) -> i16 {
        let torque = (INERTIA_KG_M2 * self.acceleration
            + VISCOUS_FRICTION_NM_S_PER_RAD * self.velocity)
            / COUNTS_PER_RAD;
        let per_mille = (torque / RATED_TORQUE_NM * 1000.0).round() + f64::from(torque_offset);
        per_mille.clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
    }

    /// Following error: target minus position, counts (after [`retarget`](Self::retarget):
    /// how far the new target is; after [`step`](Self::step): the lag).
    pub fn following_error(&self) -> f64 {
        self.target - self.position
    }
}

/// `counts` rounded and wrapped into INTEGER32.
fn round_to_i32(counts: f64) -> i32 {
    (counts.round() as i64) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.001;

    /// Follows `target(k)` for cycles 1..=n; returns the model after each cycle.
    fn run(mut model: ServoModel, n: u32, target: impl Fn(u32) -> f64) -> Vec<ServoModel> {
        (1..=n)
            .map(|k| {
                model.retarget(round_to_i32(target(k)));
                model.step(0.0, DT);
                model.clone()
            })
            .collect()
    }

    #[test]
    fn a_slow_loop_lags_an_acceleration_by_a_over_omega_squared() {
        // e'' + 2 zeta omega e' + omega^2 e = r'' with the velocity fed forward: a
        // constant acceleration a settles to e = a / omega^2.
        let (hz, a) = (2.0, 2e6); // counts/s^2
        let mut model = ServoModel::new(0.0, hz);
        for k in 1..=3000 {
            let t = f64::from(k) * DT;
            model.retarget(round_to_i32(0.5 * a * t * t));
            model.step(a * (t - 0.5 * DT), DT); // the cycle's mean velocity
        }
        let expected = a / (TAU * hz).powi(2);
        assert!(
            (model.following_error() - expected).abs() < 0.01 * expected,
            "lag {} vs a / omega^2 = {expected}",
            model.following_error()
        );
    }

    #[test]
    fn a_ramp_is_tracked_with_the_analytic_lag() {
        let per_cycle = 167; // counts: ≈ 1 rad/s
        let velocity = f64::from(per_cycle) / DT;
        for velocity_offset in [0.0, 0.5 * velocity, velocity] {
            let mut model = ServoModel::new(0.0, NATURAL_FREQUENCY_HZ);
            for k in 1..=500 {
                model.retarget(k * per_cycle);
                model.step(velocity_offset, DT);
            }
            let lag = model.ramp_lag(velocity, velocity_offset);
            assert!(
                (model.following_error() - lag).abs() < 1e-3,
                "lag {} vs analytic {lag}",
                model.following_error()
            );
            assert!((model.velocity_actual() as f64 - velocity).abs() < 2.0);
        }
        assert!(
            (ServoModel::new(0.0, NATURAL_FREQUENCY_HZ).ramp_lag(COUNTS_PER_RAD, 0.0) - 1328.04)
                .abs()
                < 0.01
        );
    }

    #[test]
    fn a_step_settles_without_overshoot() {
        let step = 10_000.0;
        let states = run(ServoModel::new(0.0, NATURAL_FREQUENCY_HZ), 100, |_| step);
        assert!(states.iter().all(|s| s.position <= step + 1e-6));
        assert!(states.windows(2).all(|w| w[1].position >= w[0].position));
        // Critically damped: 1 − (1 + ωt) e^{−ωt} of the step after t; the step is
        // interpolated over the first cycle, which delays it by half a cycle.
        let t = 0.026 - 0.5 * DT;
        let expected = step
            * (1.0
                - (1.0 + TAU * NATURAL_FREQUENCY_HZ * t) * (-TAU * NATURAL_FREQUENCY_HZ * t).exp());
        assert!((states[25].position - expected).abs() < 1.0);
        let last = states.last().unwrap();
        assert_eq!(last.position_actual(), 10_000);
        assert_eq!(last.velocity_actual(), 0);
    }

    #[test]
    fn velocity_and_torque_match_finite_differences_of_the_position() {
        // 0.5 rad at 2 Hz: up to 79 rad/s², 395 per mille.
        let amplitude = 0.5 * COUNTS_PER_RAD;
        let w = TAU * 2.0;
        let states = run(ServoModel::new(0.0, NATURAL_FREQUENCY_HZ), 1000, |k| {
            amplitude * (w * DT * f64::from(k)).sin()
        });
        let mut peak_torque = 0;
        for s in states[200..].windows(2) {
            let (a, b) = (&s[0], &s[1]);
            let dx = f64::from(b.position_actual().wrapping_sub(a.position_actual()));
            let mean_velocity = 0.5 * f64::from(a.velocity_actual() + b.velocity_actual());
            assert!((dx / DT - mean_velocity).abs() < 1e-3 * amplitude * w + 1000.0);
            let dv = f64::from(b.velocity_actual() - a.velocity_actual()) / DT;
            let velocity = 0.5 * (a.velocity + b.velocity);
            let torque = (INERTIA_KG_M2 * dv + VISCOUS_FRICTION_NM_S_PER_RAD * velocity)
                / COUNTS_PER_RAD
                / RATED_TORQUE_NM
                * 1000.0;
            let mean_torque = 0.5 * f64::from(a.torque_actual(0) + b.torque_actual(0));
            // The target is piecewise linear, so the acceleration wiggles within a cycle
            // by about ω²·a·dt²/12 (0.5 %) around the finite difference.
            let tolerance = 1.0 + 0.01 * torque.abs();
            assert!(
                (torque - mean_torque).abs() < tolerance,
                "{torque} vs {mean_torque}"
            );
            peak_torque = peak_torque.max(b.torque_actual(0));
        }
        assert!((385..=405).contains(&peak_torque), "{peak_torque}");
        assert_eq!(
            states[500].torque_actual(100),
            states[500].torque_actual(0) + 100
        );
    }

    #[test]
    fn positions_wrap_around_integer32() {
        let start = f64::from(i32::MAX) - 1000.0;
        let mut model = ServoModel::new(start, NATURAL_FREQUENCY_HZ);
        model.engage(model.position_actual());
        let mut target = model.position_actual();
        for _ in 0..200 {
            target = target.wrapping_add(100);
            model.retarget(target);
            model.step(0.0, DT);
        }
        assert!(model.position_actual() < 0, "wrapped past i32::MAX");
        assert!((model.following_error() - model.ramp_lag(100.0 / DT, 0.0)).abs() < 1.0);
        assert_eq!(round_to_i32(f64::from(i32::MAX) + 1.0), i32::MIN);
    }

    #[test]
    fn engaging_takes_the_target_nearest_the_motor() {
        let mut model = ServoModel::new(-5.0, NATURAL_FREQUENCY_HZ);
        model.engage(3);
        assert_eq!(model.following_error(), 8.0);
        model.brake();
        assert_eq!((model.velocity_actual(), model.torque_actual(0)), (0, 0));
        model.step(0.0, DT);
        assert!(model.position > -5.0, "holds the engaged target");
        let before = model.following_error();
        model.retarget(1003);
        assert!((model.following_error() - before - 1000.0).abs() < 1e-9);
    }
}
