fn main() -> std::process::ExitCode {
    silentblock::cli::main()
}
