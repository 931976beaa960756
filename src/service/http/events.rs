//! `GET /v1/analyses/{id}/events`: server-sent progress events, resumable with
//! `Last-Event-ID`.
//!
//! Every event's `id` is the job's position `ATTEMPT-POINTS-PHASE`: the attempt (how many
//! times a worker started the job: 0 while it first waits, 2 after one restart), the spin
//! points done in it and the phase running (its place among `model`, `basis`, `sweep`,
//! `critical_speeds`, `error_estimate`, `shapes`, `satellite`: 0 to 6). Positions only grow
//! within a stream (compared as number triples; the phases after the sweep come with every
//! point done, so a phase never goes back), and the same state has the same id in every
//! stream; a finished job's status has phase 7 (after them all). An id of two numbers
//! (`ATTEMPT-POINTS`, the form before phases were reported) is read as phase 0. A reconnection with `Last-Event-ID` gets no initial
//! status and only progress past that position; the final status event always comes.

use super::jobs::{job_status, record};
use super::path::ApiPath;
use super::{shutting_down, AppState};
use crate::analysis::Phase;
use crate::service::dto::{EventData, JobStatus, ProgressEvent};
use crate::service::problem::{ApiError, Problem};
use crate::service::queue::LiveState;
use crate::service::store::JobState;
use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::future;
use futures_util::stream::{self, Stream, StreamExt};
use std::convert::Infallible;
use std::time::Duration;
use tokio_stream::wrappers::WatchStream;

/// The reconnection delay suggested to clients (`retry:`).
pub const RETRY_MS: u64 = 2000;

/// Where a job is: the attempt and the spin points done in it (an event's id).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    pub attempt: u32,
    pub points: usize,
    pub phase: usize,
}

impl Position {
    fn id(self) -> String {
        format!("{}-{}-{}", self.attempt, self.points, self.phase)
    }

    fn parse(text: &str) -> Option<Position> {
        let parts: Vec<&str> = text.trim().split('-').collect();
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !(2..=3).contains(&parts.len()) || !parts.iter().all(|p| digits(p)) {
            return None;
        }
        Some(Position {
            attempt: parts[0].parse().ok()?,
            points: parts[1].parse().ok()?,
            phase: match parts.get(2) {
                Some(h) => h.parse().ok()?,
                None => 0,
            },
        })
    }

    /// A finished job's status is past every phase ([`FINISHED_PHASE`]), so that the final
    /// event's id is above the last progress event's.
    fn of(status: &JobStatus) -> Position {
        Position {
            attempt: status.attempts,
            points: status.progress.points_done,
            phase: if status.status.is_terminal() {
                FINISHED_PHASE
            } else {
                phase_index(status.progress.phase.as_deref())
            },
        }
    }
}

/// The third number of a finished job's id: after the last phase.
const FINISHED_PHASE: usize = Phase::ALL.len();

/// A phase's place in the order of `analysis::Phase` (0 without one).
fn phase_index(name: Option<&str>) -> usize {
    name.and_then(|n| Phase::ALL.iter().position(|p| p.name() == n))
        .unwrap_or(0)
}

/// The `Last-Event-ID` of a reconnection (absent or empty: a new stream).
fn last_event_id(headers: &HeaderMap) -> Result<Option<Position>, ApiError> {
    let Some(value) = headers.get("last-event-id") else {
        return Ok(None);
    };
    let text = value.to_str().unwrap_or("\u{fffd}");
    if text.trim().is_empty() {
        return Ok(None);
    }
    Position::parse(text).map(Some).ok_or_else(|| {
        ApiError::bad_parameter(
            "header",
            "last-event-id",
            format!(
                "`{}` is not an event id of this stream (ATTEMPT-POINTS-PHASE, e.g. `1-20-2`)",
                crate::service::wire::printable(text, 40)
            ),
        )
    })
}

/// Server-sent events of an analysis.
///
/// A `status` event (a `JobStatus`) first, then `progress` events (a `ProgressEvent` each) as
/// the job enters a phase and as spin points finish, then a final `status` event; the stream then ends (also when the
/// service shuts down).
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/events",
    tag = "analyses",
    params(
        ("id" = String, Path, description = "Job id"),
        ("Last-Event-ID" = Option<String>, Header, description = "Reconnection: the `id` of the last event received. The stream then skips the initial status and the progress up to it; the final status always comes.", example = "1-20-2"),
    ),
    responses(
        (status = 200, description = "`text/event-stream`. The first and the last event are `event: status` with a JobStatus as `data`; the others are `event: progress` with a ProgressEvent. Every event has an `id` `ATTEMPT-POINTS-PHASE` (the job's attempt, 0 while first queued, the spin points done in it and the phase running, 0 to 6 in the order of `progress.phase`), growing along the stream; the first event carries `retry: 2000` (ms). Reconnect with `Last-Event-ID` to continue after the last event seen.",
            content_type = "text/event-stream", body = inline(EventData)),
        (status = 400, description = "`Last-Event-ID` is not an id of this stream", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn events(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
    headers: HeaderMap,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    let resume = last_event_id(&headers)?;
    // Subscribe before reading the store, so no transition is missed in between.
    let live = ctx.pool.live(&id);
    let rx = live.as_ref().map(|l| l.subscribe());
    drop(live);
    let rec = record(&ctx, &id).await?;
    let status = job_status(&ctx, &rec);
    let terminal = rec.state.is_terminal();
    // The attempt of a running job; for a queued one, the attempt about to start.
    let run_attempt = match rec.state {
        JobState::Queued => rec.attempts + 1,
        _ => rec.attempts,
    };
    let queued_attempt = rec.attempts;
    let first_at = Position::of(&status);
    // A resumed stream skips the initial status; a finished job's only event is the final one.
    let (first, mut last) = match resume {
        Some(seen) => (None, seen),
        None if terminal => (None, first_at),
        None => (Some(status_event(&status, first_at)), first_at),
    };
    let progress = match (rx, terminal) {
        (Some(rx), false) => WatchStream::new(rx)
            .take_while(|s: &LiveState| {
                let go = !s.state.is_terminal();
                async move { go }
            })
            .filter_map(move |s| {
                let at = Position {
                    attempt: if s.state == JobState::Running {
                        run_attempt
                    } else {
                        queued_attempt
                    },
                    points: s.points_done,
                    phase: s.phase.map_or(0, Phase::index),
                };
                let event = (at > last).then(|| {
                    last = at;
                    progress_event(&s, at)
                });
                future::ready(event)
            })
            .boxed(),
        _ => stream::empty().boxed(),
    };
    let fin = {
        let ctx = ctx.clone();
        let id = id.clone();
        stream::once(async move {
            if terminal {
                return Some(status_event(&status, first_at));
            }
            // The record is written before the live channel announces the end.
            match record(&ctx, &id).await {
                Ok(rec) => {
                    let s = job_status(&ctx, &rec);
                    Some(status_event(&s, Position::of(&s)))
                }
                Err(_) => None,
            }
        })
        .filter_map(future::ready)
    };
    let stream = stream::iter(first)
        .chain(progress)
        .chain(fin)
        .take_until(shutting_down(ctx.shutdown.clone()))
        .enumerate()
        .map(|(i, ev)| {
            Ok(if i == 0 {
                ev.retry(Duration::from_millis(RETRY_MS))
            } else {
                ev
            })
        });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

fn status_event(status: &JobStatus, at: Position) -> Event {
    Event::default()
        .event("status")
        .id(at.id())
        .json_data(status)
        .unwrap_or_else(|_| Event::default().event("status").id(at.id()))
}

fn progress_event(s: &LiveState, at: Position) -> Event {
    let ev = ProgressEvent {
        status: s.state,
        points_done: s.points_done,
        points_total: s.points_total,
        spin_rad_s: s.spin_rad_s,
        phase: s.phase.map(|p| p.name().to_string()),
        seconds_left: s.seconds_left,
    };
    Event::default()
        .event("progress")
        .id(at.id())
        .json_data(&ev)
        .unwrap_or_else(|_| Event::default().event("progress").id(at.id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_order_as_number_triples_and_read_pairs_as_phase_0() {
        let p = |s: &str| Position::parse(s);
        assert_eq!(
            p("2-10"),
            Some(Position {
                attempt: 2,
                points: 10,
                phase: 0
            })
        );
        assert_eq!(
            p("2-10-3"),
            Some(Position {
                attempt: 2,
                points: 10,
                phase: 3
            })
        );
        assert!(p("1-9") < p("1-10") && p("1-2000") < p("2-0"));
        assert!(p("1-0-0") < p("1-0-1") && p("1-0-1") < p("1-1-2") && p("1-21-2") < p("1-21-3"));
        for bad in [
            "", "1", "1-", "-1", "a-1", "1-2-3-4", "1 -2", "+1-2", "1-2-",
        ] {
            assert_eq!(p(bad), None, "{bad}");
        }
        assert_eq!(p("3-7").map(|x| x.id()), Some("3-7-0".to_string()));
        assert_eq!(p("3-7-5").map(|x| x.id()), Some("3-7-5".to_string()));
        assert_eq!(phase_index(Some("satellite")), 6);
        assert!(FINISHED_PHASE > phase_index(Some("satellite")));
        assert_eq!(phase_index(Some("nonsense")), 0);
    }
}
