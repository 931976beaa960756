//! `boomcuf serve`, `openapi`, `backup` and `restore`: the service and its files.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Runs the HTTP service until it is stopped.
pub(super) fn serve(args: boomcuf::service::config::ServeArgs) -> ExitCode {
    match boomcuf::service::serve(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("boomcuf serve: {e}");
            ExitCode::from(1)
        }
    }
}

/// Copies the store of `data_dir` into `out`.
pub(super) fn backup(data_dir: &Path, out: &Path) -> ExitCode {
    match boomcuf::service::backup::backup(data_dir, out) {
        Ok(c) => {
            println!(
                "backed up {} jobs (schema version {}) to {}",
                c.jobs,
                c.schema_version,
                c.path.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("boomcuf backup: {e}");
            ExitCode::from(1)
        }
    }
}

/// Restores the backup `file` as the store of `data_dir`.
pub(super) fn restore(file: &Path, data_dir: &Path, force: bool) -> ExitCode {
    match boomcuf::service::backup::restore(file, data_dir, force) {
        Ok(c) => {
            println!(
                "restored {} jobs (schema version {}) into {}",
                c.jobs,
                c.schema_version,
                c.path.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("boomcuf restore: {e}");
            ExitCode::from(1)
        }
    }
}

/// Writes the OpenAPI document to `out` (or standard output), or compares it with `check`.
pub(super) fn openapi(out: Option<PathBuf>, check: Option<PathBuf>) -> ExitCode {
    let doc = match boomcuf::service::openapi::document() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("boomcuf: cannot encode the OpenAPI document: {e}");
            return ExitCode::from(1);
        }
    };
    if let Some(path) = check {
        return match std::fs::read_to_string(&path) {
            Ok(text) if text == doc => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!(
                    "boomcuf: {} differs from the generated OpenAPI document; regenerate it with `boomcuf openapi --out {}`",
                    path.display(),
                    path.display()
                );
                ExitCode::from(1)
            }
            Err(e) => {
                eprintln!("boomcuf: cannot read {}: {e}", path.display());
                ExitCode::from(1)
            }
        };
    }
    match out {
        Some(path) => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                if let Err(e) = std::fs::create_dir_all(dir) {
                    eprintln!("boomcuf: cannot create {}: {e}", dir.display());
                    return ExitCode::from(1);
                }
            }
            match std::fs::write(&path, doc) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("boomcuf: cannot write {}: {e}", path.display());
                    ExitCode::from(1)
                }
            }
        }
        None => {
            print!("{doc}");
            ExitCode::SUCCESS
        }
    }
}
