//! `boomcuf`: command line for the CUF boom solver (the subcommands are in `cli`).

mod cli;

fn main() -> std::process::ExitCode {
    boomcuf::heap::keep_freed_memory();
    cli::run()
}
