//! Finding and running CalculiX `ccx` on a deck (for the cross-check example and tests).

use super::calculix::{
    parse_dat, parse_node_forces, rigid_joint_stiffness_kg_m2_s2, static_pass,
    with_rigid_joint_stiffness, DatFrequencies, DeckFile, ExportError,
};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// `ccx` on `PATH` (or the file named by `BOOMCUF_CCX`), if any.
pub fn find_ccx() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("BOOMCUF_CCX") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ccx"))
        .find(|p| p.is_file())
}

#[derive(Debug, thiserror::Error)]
pub enum CcxError {
    #[error("cannot write or read in {dir}: {source}")]
    Io { dir: String, source: std::io::Error },
    #[error("ccx failed on {job} (status {status}): {tail}")]
    Failed {
        job: String,
        status: String,
        tail: String,
    },
    #[error("{0}")]
    Parse(#[from] ExportError),
}

/// One finished ccx job.
#[derive(Clone, Debug)]
pub struct CcxRun {
    pub frequencies: DatFrequencies,
    /// Wall-clock time of the `ccx` processes [s].
    pub wall_time_s: f64,
    /// The rigid joint's geometric stiffness added in a two-pass run [N m / rad].
    pub joint_stiffness: Option<[[f64; 3]; 3]>,
}

/// Runs `deck`, first its static pass when it has a rigid joint and spins: the joint's
/// constraint forces give the geometric stiffness that ccx's MPC lacks, which the second pass
/// adds as springs (docs/calculix.md, "The tip body"). Without a joint, as [`run_deck`].
pub fn run_deck_two_pass(
    ccx: &Path,
    dir: &Path,
    deck: &DeckFile,
    threads: usize,
) -> Result<CcxRun, CcxError> {
    let (Some(first), Some(joint)) = (static_pass(deck), deck.rigid_joint.as_ref()) else {
        return run_deck(ccx, dir, deck, threads);
    };
    let (dat, t1) = run_job(ccx, dir, &first, threads)?;
    let forces = parse_node_forces(&dat)?;
    let k = rigid_joint_stiffness_kg_m2_s2(joint, &forces)?;
    let Some(second) = with_rigid_joint_stiffness(deck, &k) else {
        return run_deck(ccx, dir, deck, threads);
    };
    let mut run = run_deck(ccx, dir, &second, threads)?;
    run.wall_time_s += t1;
    run.joint_stiffness = Some(k);
    Ok(run)
}

/// Writes `deck` to `dir/<job>.inp`, runs `ccx -i <job>` there with `threads` threads and
/// parses `<job>.dat`.
pub fn run_deck(
    ccx: &Path,
    dir: &Path,
    deck: &DeckFile,
    threads: usize,
) -> Result<CcxRun, CcxError> {
    let (dat, wall_time_s) = run_job(ccx, dir, deck, threads)?;
    Ok(CcxRun {
        frequencies: parse_dat(&dat)?,
        wall_time_s,
        joint_stiffness: None,
    })
}

/// Runs one job; returns the text of its `.dat` file and the wall-clock time [s].
fn run_job(
    ccx: &Path,
    dir: &Path,
    deck: &DeckFile,
    threads: usize,
) -> Result<(String, f64), CcxError> {
    let io = |source| CcxError::Io {
        dir: dir.display().to_string(),
        source,
    };
    std::fs::write(dir.join(format!("{}.inp", deck.job_name)), &deck.inp).map_err(io)?;
    let threads = threads.max(1).to_string();
    let start = Instant::now();
    let out = Command::new(ccx)
        .arg("-i")
        .arg(&deck.job_name)
        .current_dir(dir)
        .env("OMP_NUM_THREADS", &threads)
        .env("CCX_NPROC_STIFFNESS", &threads)
        .env("CCX_NPROC_EQUATION_SOLVER", &threads)
        .output()
        .map_err(io)?;
    let wall_time_s = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let failed = !out.status.success() || stdout.contains("*ERROR");
    if failed {
        let tail: Vec<&str> = stdout
            .lines()
            .filter(|l| !l.trim().is_empty())
            .rev()
            .take(6)
            .collect();
        return Err(CcxError::Failed {
            job: deck.job_name.clone(),
            status: out.status.to_string(),
            tail: tail.into_iter().rev().collect::<Vec<_>>().join(" | "),
        });
    }
    let dat = std::fs::read_to_string(dir.join(format!("{}.dat", deck.job_name))).map_err(io)?;
    Ok((dat, wall_time_s))
}
