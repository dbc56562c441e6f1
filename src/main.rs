//! The `usv` command: a thin face over the engine library (`usv-engine`): it parses
//! arguments, shows progress, handles Ctrl-C and maps errors to exit codes.

// clap writes `--help` from the argument structs' doc comments, where brackets are the
// usage notation (`X,Y,HEADING_DEG[,SPEED]`), not links: escaping them would show in --help.
#![allow(rustdoc::broken_intra_doc_links)]

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
