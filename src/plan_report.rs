//! `TpjPlanReport` and `tpj_trajectory_plan_report`: what `tpj_plan` did to make a
//! trajectory (the stages it ran and their wall time, the guide that produced the
//! jerk-limited result, its repairs and iterations, and whether the last resort was
//! taken), for logs and for judging a plan that took long.

use crate::TpjStatus;
use crate::boundary::{Failure, call, reference};
use crate::struct_size::{self, Versioned};
use crate::trajectory::TpjTrajectory;
use tpj_core::jerk::Guide;
use tpj_core::plan::PlanDetails;

/// No jerk-limited refinement ran (the torque method, or a trajectory not made by
/// `tpj_plan`).
pub const TPJ_GUIDE_NONE: u32 = 0;
/// The refinement tracked the torque-limited baseline itself (or, for
/// `TPJ_METHOD_JERK_CONVEX`, the converged convex reference).
pub const TPJ_GUIDE_BASELINE: u32 = 1;
/// It tracked the convex reference solved on a coarse grid.
pub const TPJ_GUIDE_COARSE_CONVEX: u32 = 2;
/// Reserved: the baseline with its narrow humps cut off, a guide of tpj 0.2 that is no
/// longer planned and never reported.
pub const TPJ_GUIDE_OPENED: u32 = 3;

/// What `tpj_plan` did, filled by `tpj_trajectory_plan_report`. Times are wall clock, s.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TpjPlanReport {
    /// `sizeof(TpjPlanReport)` as the caller's tpj.h has it, set by
    /// `tpj_plan_report_init`: nothing beyond it is written.
    pub struct_size: u32,
    /// The `TPJ_GUIDE_*` whose result was kept.
    pub guide: u32,
    /// Guides planned (each integrated and verified, or given up on).
    pub guides_tried: u32,
    /// Convex subproblems solved: the reference's (`TPJ_METHOD_JERK_CONVEX`) and the
    /// coarse convex guide's.
    pub convex_iterations: u32,
    /// Dents (local slow-downs found by bisection) in the kept result.
    pub dents: u32,
    /// Integration and verification rounds of the kept result.
    pub rounds: u32,
    /// Bounded-jerk integration steps in all, trials included.
    pub integration_steps: u64,
    /// The factor on the guide's sdot^2 of the kept result: 1, or less where the last
    /// resort (a uniform slow-down) was taken.
    pub slowdown: f64,
    /// All of `tpj_plan`.
    pub total_time: f64,
    /// Path evaluation and the dynamics coefficients at the grid points.
    pub coefficients_time: f64,
    /// The torque-limited baseline's reachability passes.
    pub baseline_time: f64,
    /// The convex reference's programme (`TPJ_METHOD_JERK_CONVEX`; else 0).
    pub reference_time: f64,
    /// The jerk-limited refinement, the coarse convex guide included (0 for the torque
    /// method).
    pub refinement_time: f64,
    /// The coarse convex guide's subproblems alone (0 when it was not needed).
    pub convex_guide_time: f64,
}

impl TpjPlanReport {
    /// The report of a trajectory not made by `tpj_plan`: nothing ran.
    pub(crate) fn empty() -> TpjPlanReport {
        TpjPlanReport {
            struct_size: std::mem::size_of::<TpjPlanReport>() as u32,
            guide: TPJ_GUIDE_NONE,
            guides_tried: 0,
            convex_iterations: 0,
            dents: 0,
            rounds: 0,
            integration_steps: 0,
            slowdown: 1.0,
            total_time: 0.0,
            coefficients_time: 0.0,
            baseline_time: 0.0,
            reference_time: 0.0,
            refinement_time: 0.0,
            convex_guide_time: 0.0,
        }
    }

    pub(crate) fn of(details: &PlanDetails) -> TpjPlanReport {
        let timing = details.trajectory.timing();
        let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        let mut report = TpjPlanReport {
            total_time: timing.total,
            coefficients_time: timing.coefficients,
            baseline_time: timing.passes,
            reference_time: timing.reference,
            refinement_time: timing.refinement,
            convex_iterations: count(details.reference_iterations.unwrap_or(0)),
            ..TpjPlanReport::empty()
        };
        if let Some(r) = &details.refinement {
            report.guide = match r.guide {
                Guide::Baseline => TPJ_GUIDE_BASELINE,
                Guide::CoarseConvex { .. } => TPJ_GUIDE_COARSE_CONVEX,
            };
            report.guides_tried = count(r.guide_runs.len());
            report.convex_iterations = report
                .convex_iterations
                .saturating_add(count(r.convex_iterations));
            report.dents = count(r.dents.len());
            report.rounds = count(r.rounds);
            report.integration_steps = r.steps as u64;
            report.slowdown = r.scale;
            report.convex_guide_time = r.convex_seconds;
        }
        report
    }
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers and floats.
unsafe impl Versioned for TpjPlanReport {
    const RELEASED_SIZES: &'static [usize] = &[std::mem::size_of::<TpjPlanReport>()];
    const ARGUMENT: &'static str = "report";
    const INIT: &'static str = "tpj_plan_report_init";
}

/// Fills the caller's `size` bytes at `report` with an empty report (`guide` =
/// `TPJ_GUIDE_NONE`, `slowdown` = 1, counts and times 0) and `struct_size = size`, never
/// writing past them; pass `sizeof *report` (the header's `tpj_plan_report_setup(report)`
/// does). A size smaller than any released `TpjPlanReport` is
/// `TPJ_ERR_INVALID_ARGUMENT`.
///
/// # Safety
/// `report` is NULL or points to `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_plan_report_init(
    report: *mut TpjPlanReport,
    size: usize,
) -> TpjStatus {
    call("tpj_plan_report_init", || {
        if report.is_null() {
            return Err(Failure::Null("report"));
        }
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(report, size, &TpjPlanReport::empty()) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Writes what `tpj_plan` did to make `trajectory` to `*report`, no further than
/// `report->struct_size` (set up with `tpj_plan_report_init`): the stages and their
/// times, the guide kept, the guides tried, the convex subproblems, dents, rounds and
/// integration steps, and `slowdown` < 1 when the last resort was taken. A trajectory not
/// made by `tpj_plan` reports that nothing ran. Cheap (a copy); not for the real-time
/// loop only because nothing there needs it.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `report` is NULL or a writable `TpjPlanReport`
/// whose `struct_size` was set by `tpj_plan_report_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_plan_report(
    trajectory: *const TpjTrajectory,
    report: *mut TpjPlanReport,
) -> TpjStatus {
    call("tpj_trajectory_plan_report", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let handle = unsafe { reference(trajectory, "trajectory") }?;
        if report.is_null() {
            return Err(Failure::Null("report"));
        }
        // SAFETY: non-NULL; its `struct_size` bytes writable by the caller's contract.
        unsafe { struct_size::write(report, &handle.report) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}
