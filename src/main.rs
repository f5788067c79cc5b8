fn main() -> std::process::ExitCode {
    quiet_on_closed_stdout();
    silentblock::cli::main()
}

/// A closed stdout (`silentblock simulate | head -c 1`) ends the program quietly, as it ends
/// `cat` or ripgrep: Rust ignores SIGPIPE, so every later write to the pipe would fail with
/// EPIPE and `println!` panic ("failed printing to stdout"); with the signal's default action
/// back, the first such write ends the process by SIGPIPE (the shell's exit status 141) and
/// nothing is printed. Every command, every write (stdout or stderr), one place. What a
/// command had written to its results directory is as after a kill: whole parts only.
fn quiet_on_closed_stdout() {
    #[cfg(unix)]
    // SAFETY: called first in main, before any thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
