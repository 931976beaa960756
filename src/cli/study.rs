//! `boomcuf study`: a trade study computed in this process.

use super::{print_json, read_input};
use std::process::ExitCode;

/// `boomcuf study FILE`: the study validated as the service validates it (default limits),
/// its points computed here, the table on stdout; exit status 2 for an invalid study, 1 when
/// a point failed (the table is printed all the same).
pub(super) fn study(file: &str, csv: bool, workers: Option<u16>) -> ExitCode {
    use boomcuf::trade::{expand, run_study, StudyLimits, StudyProgress, StudyRequest};
    let text = match read_input(file) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("boomcuf: cannot read {file}: {e}");
            return ExitCode::from(2);
        }
    };
    let mut de = serde_json::Deserializer::from_str(&text);
    let spec: StudyRequest = match serde_path_to_error::deserialize(&mut de) {
        Ok(s) => s,
        Err(e) => {
            let at = e.path().to_string();
            eprintln!("boomcuf: invalid study: {at}: {}", e.into_inner());
            return ExitCode::from(2);
        }
    };
    let points = match expand(&spec, &StudyLimits::default()) {
        Ok(p) => p,
        Err(errors) => {
            for e in errors {
                eprintln!("boomcuf: invalid study: {e}");
            }
            return ExitCode::from(2);
        }
    };
    let workers = workers.map_or_else(boomcuf::service::config::cores, usize::from);
    let bar = |p: StudyProgress| {
        const WIDTH: usize = 30;
        let filled = (WIDTH * p.done).checked_div(p.total).unwrap_or(WIDTH);
        eprint!(
            "\r[{}{}] {}/{} analyses done, {} running",
            "#".repeat(filled),
            ".".repeat(WIDTH - filled),
            p.done,
            p.total,
            p.running
        );
        if p.done == p.total {
            eprintln!();
        }
    };
    let table = run_study(&spec, &points, workers, &bar);
    let failed = table.rows.iter().any(|r| r.status != "succeeded");
    let code = if csv {
        print!("{}", boomcuf::trade::csv(&table));
        ExitCode::SUCCESS
    } else {
        print_json(&table)
    };
    if failed {
        eprintln!("boomcuf: some points failed (see their `error`)");
        return ExitCode::from(1);
    }
    code
}
