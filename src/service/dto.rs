//! The service's own JSON types (the analysis request and result are `crate::analysis`'s).

use super::queue::LiveState;
use super::store::{JobError, JobRecord, JobState};
use crate::analysis::AnalysisResult;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// How far a job has got.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobProgress {
    /// Spin points finished.
    pub points_done: usize,
    /// Spin points of the sweep.
    pub points_total: usize,
    /// `points_done / points_total`, 0 to 1.
    pub fraction: f64,
    /// The spin rate finished last [rad/s] (while running).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_rad_s: Option<f64>,
    /// The phase running (while running): `model`, `basis`, `sweep`, `critical_speeds`,
    /// `error_estimate`, `shapes` or `satellite`, in that order (each only where the request
    /// asks for it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<String>, example = "sweep")]
    pub phase: Option<String>,
    /// The estimated time left (while running) [s]: the cost model's estimate of the work
    /// left, rescaled by how fast the job has gone so far (docs/service.md, "Progress").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds_left: Option<f64>,
}

/// Related resources of a job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobLinks {
    #[serde(rename = "self")]
    pub self_: String,
    /// The validated request, every default filled in (what was computed).
    pub input: String,
    /// Server-sent progress events.
    pub events: String,
    /// The result, once the job has succeeded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub result: Option<String>,
    /// Template of the mode-shape meshes, once the job has succeeded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode_shapes: Option<String>,
}

/// An analysis job: status, progress, timestamps (RFC 3339, UTC) and error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(example = json!({
    "id": "3f2a9c41d07be5a8",
    "label": "tip mass 0.5, 0-20 rad/s",
    "status": "running",
    "progress": {"points_done": 7, "points_total": 21, "fraction": 0.3333333333333333, "spin_rad_s": 6.0},
    "solver_version": "boomcuf 0.1.0",
    "created_at": "2025-06-01T12:00:00.000Z",
    "started_at": "2025-06-01T12:00:00.012Z",
    "finished_at": null,
    "attempts": 1,
    "solve_seconds": null,
    "error": null,
    "links": {"self": "/v1/analyses/3f2a9c41d07be5a8", "input": "/v1/analyses/3f2a9c41d07be5a8/input",
              "events": "/v1/analyses/3f2a9c41d07be5a8/events"}
}))]
pub struct JobStatus {
    pub id: String,
    /// The submitter's name for the job (`label` of the submission that created it; `null`
    /// without one). Not part of the job's identity: an identical request submitted with
    /// another label gets this job, its label unchanged.
    pub label: Option<String>,
    pub status: JobState,
    pub progress: JobProgress,
    /// Solver that computes (computed) the job; part of its identity.
    pub solver_version: String,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// Times a worker started the job (above 1 after a restart interrupted it).
    pub attempts: u32,
    /// Wall time of the analysis [s], once finished.
    pub solve_seconds: Option<f64>,
    /// Why the job failed.
    pub error: Option<JobError>,
    pub links: JobLinks,
    /// Only in the answer to `POST /v1/analyses` when the job has succeeded (an identical
    /// earlier job, or `Prefer: wait=N`): the result, as `GET .../result` returns it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<AnalysisResult>)]
    pub result: Option<serde_json::Value>,
}

impl JobStatus {
    /// The status of a stored job, with the live progress of a running one.
    pub fn from_record(rec: &JobRecord, live: Option<LiveState>) -> JobStatus {
        let base = format!("/v1/analyses/{}", rec.id);
        let (mut done, mut total, mut spin) = (rec.points_done, rec.points_total, None);
        let (mut phase, mut left) = (None, None);
        if let Some(l) = live {
            if l.state == JobState::Running && rec.state == JobState::Running {
                (done, total, spin) = (l.points_done, l.points_total, l.spin_rad_s);
                (phase, left) = (l.phase.map(|p| p.name().to_string()), l.seconds_left);
            }
        }
        let succeeded = rec.state == JobState::Succeeded;
        JobStatus {
            id: rec.id.clone(),
            label: rec.label.clone(),
            status: rec.state,
            progress: JobProgress {
                points_done: done,
                points_total: total,
                fraction: if total > 0 {
                    done as f64 / total as f64
                } else {
                    0.0
                },
                spin_rad_s: spin,
                phase,
                seconds_left: left,
            },
            solver_version: rec.solver_version.clone(),
            created_at: rec.created_at.clone(),
            started_at: rec.started_at.clone(),
            finished_at: rec.finished_at.clone(),
            attempts: rec.attempts,
            solve_seconds: rec.solve_seconds,
            error: rec.error.clone(),
            links: JobLinks {
                input: format!("{base}/input"),
                events: format!("{base}/events"),
                result: succeeded.then(|| format!("{base}/result")),
                mode_shapes: succeeded.then(|| format!("{base}/modes/{{k}}?spin={{spin_rad_s}}")),
                self_: base,
            },
            result: None,
        }
    }
}

/// A page of jobs, newest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobList {
    pub items: Vec<JobStatus>,
    /// Pass as `cursor` to get the next (older) page; absent on the last page.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub next_cursor: Option<String>,
    /// The next page's URL, with the same filters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub next: Option<String>,
}

/// A `progress` server-sent event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ProgressEvent {
    pub status: JobState,
    pub points_done: usize,
    pub points_total: usize,
    /// The spin rate finished last [rad/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_rad_s: Option<f64>,
    /// The phase running and the estimated time left [s], as in `JobProgress`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<String>, example = "sweep")]
    pub phase: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds_left: Option<f64>,
}

/// A ready-made request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PresetInfo {
    pub name: String,
    pub description: String,
    /// `GET` it for the full request (every field explicit).
    pub href: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Health {
    /// `ok`.
    pub status: String,
    pub solver_version: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Readiness {
    /// `ready` or `not_ready`.
    pub status: String,
    /// The store answers a query.
    pub store: bool,
    pub workers: usize,
    pub workers_alive: usize,
    /// Would a new job be taken? False while shutting down, with the queue full or the
    /// store unavailable.
    pub accepting_jobs: bool,
    pub queue_depth: usize,
    pub queue_capacity: usize,
    /// Why it is not ready (empty when ready): `store_unavailable`, `workers_lost`,
    /// `shutting_down`, `queue_full`.
    pub reasons: Vec<String>,
    /// What is wrong with the store, naming the database file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub store_error: Option<String>,
}

/// The data of a server-sent event: a `JobStatus` (`event: status`, the first and the last
/// event of a stream) or a `ProgressEvent` (`event: progress`, the others).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum EventData {
    Status(Box<JobStatus>),
    Progress(ProgressEvent),
}

/// Where a study is: `running` while any point is queued or running; then `succeeded`
/// (every point did), `failed` (some point failed or was cancelled on its own) or
/// `cancelled` (the study was).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StudyState {
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

/// How many of a study's points are in each state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StudyCounts {
    pub total: usize,
    pub queued: usize,
    pub running: usize,
    pub succeeded: usize,
    pub failed: usize,
    pub cancelled: usize,
}

/// Related resources of a study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StudyLinks {
    #[serde(rename = "self")]
    pub self_: String,
    /// The table, JSON.
    pub table: String,
    /// The table, CSV.
    pub table_csv: String,
}

/// A trade study: its progress over all points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(example = json!({
    "id": "9c1e07a2b34f5d68",
    "status": "running",
    "created_at": "2025-06-01T12:00:00.000Z",
    "cancelled_at": null,
    "points": {"total": 6, "queued": 3, "running": 2, "succeeded": 1, "failed": 0, "cancelled": 0},
    "fraction": 0.4,
    "links": {"self": "/v1/studies/9c1e07a2b34f5d68", "table": "/v1/studies/9c1e07a2b34f5d68/table",
              "table_csv": "/v1/studies/9c1e07a2b34f5d68/table?format=csv"}
}))]
pub struct StudyStatus {
    pub id: String,
    pub status: StudyState,
    pub created_at: String,
    pub cancelled_at: Option<String>,
    pub points: StudyCounts,
    /// Spin points done over all points' spin points, 0 to 1 (finished points count whole).
    pub fraction: f64,
    pub links: StudyLinks,
}

/// A study's table: one row per point, its parameters and chosen outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StudyTableAnswer {
    pub id: String,
    pub status: StudyState,
    /// The parameters' names, in column order.
    pub parameters: Vec<String>,
    /// What the rows report.
    pub outputs: crate::trade::StudyOutputs,
    pub rows: Vec<crate::trade::StudyRow>,
}
