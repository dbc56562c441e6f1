//! The `usv` command: a thin face over the engine library (`usv-engine`): it parses
//! arguments, shows progress, handles Ctrl-C and maps errors to exit codes.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
