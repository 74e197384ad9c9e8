//! The `comb` binary: command line in, exit code out (0 success, 1 failure, 2 bad input). All work is in the library.

fn main() -> std::process::ExitCode {
    comb::cli::main()
}
