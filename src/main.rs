//! The `granclust` binary: parse arguments, run, map the outcome to an exit code
//! (0 ok, 1 a comparison failed, 2 error).

mod cli;

fn main() -> std::process::ExitCode {
    std::process::ExitCode::from(cli::main())
}
