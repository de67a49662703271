//! The `lsfm` binary: all logic lives in the library (`lsfm::cli`).

fn main() -> std::process::ExitCode {
    lsfm::cli::main()
}
