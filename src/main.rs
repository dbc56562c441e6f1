//! The `usv` command: a thin skin over the library crates (see `usv::cli`).

use std::process::ExitCode;

fn main() -> ExitCode {
    usv::cli::main()
}
