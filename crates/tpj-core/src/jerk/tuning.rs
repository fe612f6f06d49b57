//! Every constant of the jerk-limited refinement, in one place: [`Tuning`], whose
//! [`Tuning::DEFAULT`] is what tpj plans with. Each field says what it does and what chose
//! its value; `docs/jerk-tuning.md` holds the corpus measurements (tuning half only) and
//! the command that makes them (`cargo bench -p tpj-corpus --bench corpus -- --tune
//! name=value`). The numerical settings of the convex reference's interior-point solver
//! (`interior.rs`) and the verification's rounding tolerance (`verify.rs`) are not
//! planner heuristics and stay with their code.

use super::Guide;
use super::convex::JerkPoints;

/// The constants of the jerk-limited refinement ([`super::refine`]). Units are relative
/// (fractions) unless a field says otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    // ---- margins
    /// Relative margin of the torque, velocity and acceleration limits the tracking law
    /// aims at; a step fails at half of it. Far above the dynamics table's interpolation
    /// error (1.2e-7 of the coefficients) and far below anything a user sees.
    pub limit_margin: f64,
    /// The same for the jerk limits.
    pub jerk_margin: f64,

    // ---- the guides (the portfolio)
    /// The guides in the order they are tried (see [`Guide`]). Which one is fastest
    /// depends on the path: tracking every hump of the baseline pays on smooth paths, and
    /// the coarse convex profile has the long flat stretches below every valley of the
    /// baseline that dents do not find (11-12% shorter plans on the 6-axis arms'
    /// pick-and-place cubic splines). The baseline's morphological openings (its humps
    /// narrower than 0.2 s and 0.3 s cut off) were guides too: on the corpus's tuning
    /// half, once the forward sweep lands wherever a bridge can reach the landing
    /// profile, they won on no case, and without them every plan there is the same
    /// (T / reference 1.0014 / 1.0151 / 1.0420). The coarse convex profile is tracked
    /// without a lookahead (braking infinite): a jerk-limited profile anticipates its own
    /// corners, and the lookahead, planning with a share of the braking rate, brakes
    /// before every one of them. On the corpus's tuning half (one run each against the
    /// same reference, 2026-12-24) T over the reference's median / p95 / max and the
    /// planning time over the torque-only plan's median read, with the convex guide
    /// tracked twice at the brakings (0.7, 0.5) 1.0012 / 1.0081 / 1.0236 and 24.1x;
    /// (inf, 0.7) 1.0005 / 1.0076 / 1.0129, 26.1x; (0.7, inf) 1.0007 / 1.0076 / 1.0129,
    /// 25.0x; (inf, 0.5) 1.0005 / 1.0081 / 1.1524, 25.8x; (0.85, 0.6) 1.0012 / 1.0114 /
    /// 1.0254; (0.9, 0.7) 1.0009 / 1.0098 / 1.0236. A second tracking at 0.7 after the
    /// one without a lookahead (2026-12-25, planned on 37 of the tuning half's 162 cases)
    /// won on one of them, by 0.036%; without it the same T / reference (1.0007 / 1.0078
    /// / 1.0145; held-out half: every plan the same) and 0.79 of the planning time on the
    /// cases that planned it (p95 of time over the torque-only plan 164x against 190x),
    /// so it is not tried. The shipped Fig. 6 path on cubic splines is one it won on
    /// (3.8672 s against 3.9220 s at 250 rad/s^3, 1.4%); a shipped path alone chooses no
    /// constant.
    pub guides: [Guide; 2],
    /// The guides after the first are planned only when the first comes out more than
    /// this factor slower than the baseline (from rest to rest, than the longer of the
    /// baseline and the rest-to-rest motion under the uniform path jerk, which is what a
    /// move dominated by the jerk limit costs): where the jerk limit costs that much, the
    /// baseline has humps the jerk-limited profile cannot follow, which is where the
    /// others won (the shipped pick-and-place paths, 1.17-1.6x, 0.5-12% shorter plans); on
    /// 56 random smooth paths (1.01-1.13x) they never won and doubled the planning time.
    /// On the corpus's tuning half 1.05 is 0.26% shorter at p95 for 38% more planning
    /// time.
    pub guide_penalty: f64,
    /// They are planned too when the first plan's dents lower the baseline by more than
    /// this fraction of its duration (`target::dent_cost`): the dents found valleys
    /// that a jerk-limited profile spreads wider than they do. On the corpus's tuning half
    /// (one run each, against the same reference, 2026-12-24) T over the reference's
    /// median / p95 / max and the planning time over the torque-only plan's median read,
    /// without the rule 1.0015 / 1.0152 / 1.0420 and 24.6x; with 0.05 1.0015 / 1.0146 /
    /// 1.0296, 24.9x; 0.03 1.0015 / 1.0119 / 1.0296, 25.5x; 0.02 1.0015 / 1.0082 /
    /// 1.0296, 27.1x; 0.01 1.0014 / 1.0081 / 1.0296, 30.4x; 0.005 1.0012 / 1.0081 /
    /// 1.0296, 38.8x. 0.02 is where the p95 stops falling.
    pub dent_cost: f64,
    /// A guide is given up as soon as it falls behind the best one so far by more than
    /// this fraction of that one's duration.
    pub behind: f64,
    /// Grid points of [`Guide::CoarseConvex`]'s convex problem, which is solved only where
    /// the best plan so far needed dents (a short path that the first guide follows without
    /// any would pay 50x its time for it). On the shipped pick-and-place paths 200 points
    /// put every plan within 2.1% of the converged reference, 150 and 250 within 2.9% and
    /// 2.6%, 100 within 3.4%; on the corpus's tuning half 100 and 400 each take the last
    /// resort (on 1 and 5 cases). Never more than the plan's grid points: on a grid of 100
    /// points the guide on 200 came out up to 9.7% slower than the convex problem on the
    /// plan's own grid (erd-xarm7/pick-place/2: 1.9763 s against 1.8024 s, the finer grid
    /// imposing more rows); capped, the corpus's tuning half reads T over the reference's
    /// median / p95 / max 1.0012 / 1.0081 / 1.0236 against 1.0015 / 1.0082 / 1.0296, and
    /// the planning time over the torque-only plan's median / p95 24.1x / 239x against
    /// 27.1x / 347x (one run each, 2026-12-24).
    pub convex_guide_points: usize,
    /// At least this many of those grid points per piece of the path on average (between
    /// two of its breakpoints: the waypoints of a waypoint spline, a cubic spline's knots;
    /// the grid is uniform in s, or on each piece of a cubic spline), so that the guide
    /// resolves what the path does on its pieces: a dense polyline of 100-300 waypoints
    /// has more pieces than 200 points resolve. On the dense polylines of the
    /// corpus's tuning half (18 cases, the only kind with more than 66 pieces), T over the
    /// reference's median / p95 / max and the planning time over the torque-only plan's
    /// median read, with 0 (off), 1, 2, 3, 4 and 6: 1.0290 / 1.1308 / 1.1317 and 170x;
    /// 1.0290 / 1.1104 / 1.1308, 182x; 1.0147 / 1.0356 / 1.0421, 213x; 1.0053 / 1.0269 /
    /// 1.0421, 244x; 1.0034 / 1.0320 / 1.0421, 283x; 1.0008 / 1.0292 / 1.0421, 375x.
    /// 3 is where the gain per cost falls off.
    pub convex_guide_points_per_piece: usize,
    /// Where its jerk rows sit ([`JerkPoints`]). On the corpus's tuning half (against the
    /// same reference, one run each, 2026-12-24) T over the reference's median / p95 / max
    /// and the planning time over the torque-only plan's median / p95 read: with
    /// `Segments` 1.0015 / 1.0154 / 1.0421 and 31.6x / 397x; with `SegmentEnds` 1.0016 /
    /// 1.0154 / 1.0421 and 30.3x / 312x (dense polylines 16% faster to plan, their p95
    /// 1.0305 against 1.0269, pick and place 1.0029 against 1.0018 at the median); with
    /// `Midpoints`, blind to the jumps of du/ds, one dense polyline fails.
    pub convex_guide_rows: JerkPoints,
    /// The relative change of duration between two solved iterates at which its
    /// sequential subproblems stop (a guide needs the shape, not the last 1e-4); its
    /// subproblems are solved to the end, without the reference's certificate
    /// ([`super::convex::ConvexJerkOptions::certify`]). With the certificate, the guides of
    /// the corpus's tuning half changed, and on ur5e/dense-polyline/2 at N = 2000 both
    /// their trackings failed, leaving a plan 15% longer (`cargo bench -p tpj-corpus
    /// --bench corpus -- --reference`, 2026-12-24).
    pub convex_guide_tolerance: f64,
    /// The duality gap each subproblem is solved to (the same guide duration to 1e-6 as
    /// with 1e-10).
    pub convex_guide_gap: f64,
    /// Share of the braking rate the lookahead plans with on the torque-limited baseline,
    /// whose torque switches are corners no jerk-limited profile
    /// follows (the dents find them). 0.65 plans shorter on both halves of the corpus but
    /// takes 28-46% more planning time and chatters more on the Fig. 6 path: not taken.
    pub braking_cornered: f64,
    /// The same on a jerk-limited profile (the convex reference, coarse or converged),
    /// which the sweep can follow closely. Tracking the converged reference, 0.5 braked
    /// early at every peak and came out 0.6-3.7% slower than it on the shipped paths (mean
    /// 1.9%), 0.7 0.3-2.0% (mean 0.95%), and with 0.9 the dents came back (up to 3.1%).
    pub braking_jerk_limited: f64,

    // ---- the dents
    /// Deepest dent tried (relative lowering of x). On the corpus's tuning half (one run
    /// each against the same reference, 2026-12-25, `depth_resolution` 0.01875 and
    /// `dent_width_spacings` 4), the first
    /// guide (the baseline) failed on 26 of 162 cases with 0.6, 21 with 0.7, 12 with 0.8
    /// and 3 with 0.9, nearly all at a joint's jerk where the joint reverses (the state
    /// terms 3 q'' sdot sddot + q''' sdot^3 alone exceed its limit unless sdot is low); T
    /// over the reference's median / p95 / max read 1.0005 / 1.0079 / 1.0150 with 0.6, 0.7
    /// and 0.8 (6 and 9 plans changed, by -0.03% to +0.13%), 1.0005 / 1.0082 / 1.0157 with
    /// 0.9 (30 changed) and 1.0009 / 1.0086 / 1.1358 with 0.95. The planning time over the
    /// torque-only plan's median read 24.1x, 25.4x, 24.1x and 28.9x: the other guides are
    /// still planned where the dents cost much. 0.8 takes 12% more integration steps than
    /// 0.6 (3.93 M against 3.51 M summed over the tuning half) for the same plans: not
    /// taken.
    pub max_depth: f64,
    /// A dent's depth is found to this resolution (relative lowering of x): the
    /// shallowest depth on its grid, doubling from it, under which the sweep passes, or
    /// bisected above the largest grid depth below `max_depth`. 62% of the tuning half's
    /// dents are the shallowest (0.01875 = 0.6 / 32).
    pub depth_resolution: f64,
    /// A dent's half-width (path units) is first the path distance travelled in this
    /// time (s) at the failure's sdot ...
    pub dent_width_time: f64,
    /// ... and at least this many grid spacings (the target is resolved on the grid).
    /// On the corpus's tuning half (one run each against the same reference,
    /// 2026-12-25), against 4 spacings: with 2 the integration steps summed 3.51 M ->
    /// 2.84 M, 49 plans changed (33 shorter and 10 longer by more than 1e-4, -2.2% ..
    /// +0.22%, mean -0.07%), T over the reference's median / p95 / max 1.0004 / 1.0076 /
    /// 1.0150 against 1.0005 / 1.0079 / 1.0150, 48 cases planned more guides against 51;
    /// with 1, 2.75 M steps, the same durations' statistics and more chatter (5.9 jerk
    /// swings a second at the median against 5.6).
    pub dent_width_spacings: f64,
    /// Times a dent is widened (x2) before the stretch is declared infeasible. On the
    /// corpus's tuning half (2026-12-25, against the same reference) 4, 5 and 6 give the
    /// same 162 plans as 8, with 6%, 4% and 2.5% fewer integration steps (2.80 M -> 2.63,
    /// 2.69, 2.73 M: the first guides that fail give up sooner); 3 changes 7 plans (up to
    /// +4.2%) and slows one down. 8 keeps the margin from that edge.
    pub max_widenings: usize,
    /// A dent of width w passes when the sweep gets this far beyond the failure it
    /// repairs, in units of w (a failure further on is repaired by a dent of its own).
    pub pass_margin: f64,
    /// Verification rounds before giving up.
    pub max_rounds: usize,
    /// A violation that the verification finds at 1 kHz (the sweeps check the limits
    /// only at their steps) is repaired by a dent centred on it, of half-width the path
    /// distance travelled in this time (s) at its sdot, at least `dent_width_spacings`
    /// grid spacings. On the corpus's tuning half (one run each against the same
    /// reference, 2026-12-25, with the depths below; 6 of its 162 plans take a second
    /// round), 0.02 reads T over the reference (median / p95 / max) 1.0006 / 1.0079 /
    /// 1.0141, 0.01 1.0006 / 1.0080 / 1.0141, and `dent_width_time` (0.05 s) 1.0006 /
    /// 1.0080 / 1.0141: the tuning half does not tell them apart, so 0.02 stays (a
    /// violation between two steps is local; on the held-out half, reported only, 0.05 s
    /// made erd-xarm7/pick-place/1 0.55% longer) ...
    pub repair_width_time: f64,
    /// ... and of depth this many times its excess (ratio to the limit - 1) plus
    /// `depth_resolution`, at most `max_depth`; a violation inside the last repaired
    /// one's dent is left to it. Against a depth floor of 1e-3, at most 0.2 and
    /// violations half a width apart, on the tuning half: 6 plans changed (3 shorter, 2
    /// longer by more than 1e-4, -1.2% .. +0.06%), T over the reference 1.0006 / 1.0079
    /// / 1.0141 against 1.0007 / 1.0086 / 1.0150; gains of 2, 4 and 8 read the same.
    pub repair_depth_gain: f64,
    /// Total dents before giving up.
    pub max_dents: usize,
    /// The last resort: when no dent makes the integration pass, the whole target is
    /// lowered to these fractions of the guide's x in turn and the refinement starts
    /// again (the corpus reaches the second on none of its 324 cases, 2026-12-25).
    pub global_scales: [f64; 6],

    // ---- budgets (they bound the work, not the result of a plan that succeeds)
    /// Integration steps one guide may spend, trials included, in sweeps over the path
    /// (a plan that succeeds takes 3-35).
    pub step_budget: usize,
    /// Longest sweep, in sweeps over the path.
    pub max_sweep_length: usize,
    /// Most integration steps a sweep over the path may take (4000 s of trajectory at
    /// the default step, the servo period of 1 ms): time and memory grow with the
    /// duration over the step, and a longer plan is refused up front rather than left to
    /// run for hours and exhaust memory.
    pub max_sweep_steps: f64,
    /// Largest |path jerk| a step uses, in units of the path jerk of a uniform motion at
    /// the jerk limits (`Problem::jerk_cap` of the sweeps): where q' vanishes the jerk
    /// limits allow any path jerk, which one step cannot follow.
    pub jerk_cap_factor: f64,
    /// A baseline whose x at an interior grid point is at most this fraction of its
    /// largest x has come to rest there.
    pub stop_fraction: f64,

    // ---- the tracking law of a sweep
    /// Fraction of the braking rate the tracking law plans with (the lookahead's is the
    /// target's: `braking_cornered` or `braking_jerk_limited`).
    pub kappa: f64,
    /// Gain of the law's linear part, per step: the gap closes by about this fraction of
    /// itself per step.
    pub linear_gain: f64,
    /// Number of lookahead distances (doubling from one step).
    pub lookahead: usize,
    /// Fraction of the width of the jerk-feasible path accelerations the aim keeps away
    /// from either edge.
    pub guide_backoff: f64,
    /// Share of the other joints' path-jerk authority a joint's state terms may rely on.
    pub jerk_room_share: f64,
    /// Path velocity below which rates use this value, 1/s (no division by 0 at rest).
    pub v_floor: f64,
    /// Relative overshoot of the baseline (or landing profile) that counts as a failure:
    /// beyond it the profile is above every torque-feasible one (up to the baseline's
    /// discretization).
    pub ceiling_tolerance: f64,
    /// A step skips the checks of its middle where both of its ends are this clear of the
    /// limits: for torque and velocity, the path acceleration inside the admissible
    /// interval by this fraction of its width and x that far below the velocity limits;
    /// for the jerk, the path jerk inside the jerk interval by this fraction of its width.
    pub mid_check_clearance: f64,
    /// Halvings of a failing step before its failure counts.
    pub max_halvings: u32,
    /// Longest bridge step onto the landing profile, in integration steps.
    pub landing_steps: f64,
    /// A backward sweep stops once it has tracked the undented baseline this closely ...
    pub settle_gap: f64,
    /// ... for this many consecutive steps.
    pub settle_steps: usize,
}

impl Tuning {
    /// What tpj plans with.
    pub const DEFAULT: Tuning = Tuning {
        limit_margin: 1e-4,
        jerk_margin: 1e-3,
        guides: [
            Guide::Baseline,
            Guide::CoarseConvex {
                braking: f64::INFINITY,
            },
        ],
        guide_penalty: 1.15,
        dent_cost: 0.02,
        behind: 0.02,
        convex_guide_points: 200,
        convex_guide_points_per_piece: 3,
        convex_guide_rows: JerkPoints::Segments,
        convex_guide_tolerance: 1e-2,
        convex_guide_gap: 1e-7,
        braking_cornered: 0.5,
        braking_jerk_limited: 0.7,
        max_depth: 0.6,
        depth_resolution: 0.01875,
        dent_width_time: 0.05,
        dent_width_spacings: 2.0,
        max_widenings: 8,
        pass_margin: 0.25,
        max_rounds: 8,
        repair_width_time: 0.02,
        repair_depth_gain: 4.0,
        max_dents: 2000,
        global_scales: [1.0, 0.9, 0.75, 0.5, 0.25, 0.1],
        step_budget: 60,
        max_sweep_length: 20,
        max_sweep_steps: 4e6,
        jerk_cap_factor: 1e3,
        stop_fraction: 1e-9,
        kappa: 0.5,
        linear_gain: 0.1,
        lookahead: 10,
        guide_backoff: 0.1,
        jerk_room_share: 0.8,
        v_floor: 1e-9,
        ceiling_tolerance: 2e-3,
        mid_check_clearance: 0.05,
        max_halvings: 6,
        landing_steps: 32.0,
        settle_gap: 1e-6,
        settle_steps: 16,
    };

    /// Sets the field `name` (as spelled in this struct) to `value`, parsed as its type:
    /// how a study of the planner overrides one constant (the corpus bench's `--tune`).
    /// The guides are set as a whole by `guides=baseline,coarse-convex:inf` (exactly two), `convex_guide_rows` by `segments`, `midpoints` or `segment-ends`.
    /// Errors name the field or the value.
    pub fn set(&mut self, name: &str, value: &str) -> Result<(), String> {
        fn parse<T: std::str::FromStr>(name: &str, value: &str) -> Result<T, String> {
            value
                .parse()
                .map_err(|_| format!("--tune {name}={value}: not a valid value for {name}"))
        }
        match name {
            "limit_margin" => self.limit_margin = parse(name, value)?,
            "jerk_margin" => self.jerk_margin = parse(name, value)?,
            "guide_penalty" => self.guide_penalty = parse(name, value)?,
            "dent_cost" => self.dent_cost = parse(name, value)?,
            "behind" => self.behind = parse(name, value)?,
            "convex_guide_points" => self.convex_guide_points = parse(name, value)?,
            "convex_guide_points_per_piece" => {
                self.convex_guide_points_per_piece = parse(name, value)?;
            }
            "convex_guide_tolerance" => self.convex_guide_tolerance = parse(name, value)?,
            "convex_guide_gap" => self.convex_guide_gap = parse(name, value)?,
            "braking_cornered" => self.braking_cornered = parse(name, value)?,
            "braking_jerk_limited" => self.braking_jerk_limited = parse(name, value)?,
            "max_depth" => self.max_depth = parse(name, value)?,
            "depth_resolution" => self.depth_resolution = parse(name, value)?,
            "dent_width_time" => self.dent_width_time = parse(name, value)?,
            "dent_width_spacings" => self.dent_width_spacings = parse(name, value)?,
            "max_widenings" => self.max_widenings = parse(name, value)?,
            "pass_margin" => self.pass_margin = parse(name, value)?,
            "max_rounds" => self.max_rounds = parse(name, value)?,
            "repair_width_time" => self.repair_width_time = parse(name, value)?,
            "repair_depth_gain" => self.repair_depth_gain = parse(name, value)?,
            "max_dents" => self.max_dents = parse(name, value)?,
            "step_budget" => self.step_budget = parse(name, value)?,
            "max_sweep_length" => self.max_sweep_length = parse(name, value)?,
            "max_sweep_steps" => self.max_sweep_steps = parse(name, value)?,
            "jerk_cap_factor" => self.jerk_cap_factor = parse(name, value)?,
            "stop_fraction" => self.stop_fraction = parse(name, value)?,
            "kappa" => self.kappa = parse(name, value)?,
            "linear_gain" => self.linear_gain = parse(name, value)?,
            "lookahead" => self.lookahead = parse(name, value)?,
            "guide_backoff" => self.guide_backoff = parse(name, value)?,
            "jerk_room_share" => self.jerk_room_share = parse(name, value)?,
            "v_floor" => self.v_floor = parse(name, value)?,
            "ceiling_tolerance" => self.ceiling_tolerance = parse(name, value)?,
            "mid_check_clearance" => self.mid_check_clearance = parse(name, value)?,
            "max_halvings" => self.max_halvings = parse(name, value)?,
            "landing_steps" => self.landing_steps = parse(name, value)?,
            "settle_gap" => self.settle_gap = parse(name, value)?,
            "settle_steps" => self.settle_steps = parse(name, value)?,
            "guides" => self.guides = parse_guides(value)?,
            "convex_guide_rows" => {
                self.convex_guide_rows = match value {
                    "segments" => JerkPoints::Segments,
                    "midpoints" => JerkPoints::Midpoints,
                    "segment-ends" => JerkPoints::SegmentEnds,
                    _ => {
                        return Err(format!(
                            "--tune convex_guide_rows={value}: not segments, midpoints or \
                             segment-ends"
                        ));
                    }
                };
            }
            _ => return Err(format!("--tune {name}: no such constant in jerk::Tuning")),
        }
        Ok(())
    }
}

impl Default for Tuning {
    fn default() -> Tuning {
        Tuning::DEFAULT
    }
}

/// Two guides from `baseline` and `coarse-convex:BRAKING`, comma-separated.
fn parse_guides(value: &str) -> Result<[Guide; 2], String> {
    let guide = |item: &str| -> Result<Guide, String> {
        let number = |text: &str| {
            text.parse::<f64>()
                .map_err(|_| format!("--tune guides: {item} has no valid number"))
        };
        match item.split_once(':') {
            None if item == "baseline" => Ok(Guide::Baseline),
            Some(("coarse-convex", braking)) => Ok(Guide::CoarseConvex {
                braking: number(braking)?,
            }),
            _ => Err(format!(
                "--tune guides: {item} is not baseline or coarse-convex:B"
            )),
        }
    };
    let guides = value.split(',').map(guide).collect::<Result<Vec<_>, _>>()?;
    let count = guides.len();
    guides
        .try_into()
        .map_err(|_| format!("--tune guides: {count} guides given, exactly 2 needed"))
}

#[cfg(test)]
mod tests {
    use super::{Guide, Tuning};

    #[test]
    fn set_changes_one_field_and_names_what_is_wrong() {
        let mut t = Tuning::DEFAULT;
        t.set("kappa", "0.6").unwrap();
        t.set("lookahead", "12").unwrap();
        assert_eq!((t.kappa, t.lookahead), (0.6, 12));
        assert_eq!(
            Tuning {
                kappa: 0.5,
                lookahead: 10,
                ..t.clone()
            },
            Tuning::DEFAULT
        );
        t.set("guides", "coarse-convex:0.4,baseline").unwrap();
        assert_eq!(t.guides[0], Guide::CoarseConvex { braking: 0.4 });
        assert_eq!(t.guides[1], Guide::Baseline);
        let error = |name: &str, value: &str| Tuning::DEFAULT.clone().set(name, value).unwrap_err();
        assert!(error("kapa", "1").contains("no such constant"));
        assert!(error("lookahead", "1.5").contains("lookahead"));
        assert!(error("guides", "baseline").contains("exactly 2"));
        t.set("convex_guide_rows", "midpoints").unwrap();
        assert_eq!(t.convex_guide_rows, super::JerkPoints::Midpoints);
        assert!(error("convex_guide_rows", "ends").contains("segment-ends"));
        assert!(error("guides", "baseline,fast").contains("fast"));
    }
}
