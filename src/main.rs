fn main() -> std::process::ExitCode {
    quiet_on_closed_stdout();
    quiet_display_probe();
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

/// The Vulkan loader's probe for a display (libwayland's `wl_display_connect`, through
/// wgpu's instance) prints `error: XDG_RUNTIME_DIR is invalid or not set in the environment.`
/// on stderr wherever that variable is unset (a container, ssh, cron), twice on every command
/// that opens a backend, on a run that succeeds. Where it is unset, it is set to a private
/// empty folder of this user (`$TMPDIR/silentblock-runtime-UID`, mode 0700), which holds no
/// display: the probe finds none, quietly, as it finds none anyway. A folder there that is not
/// this user's alone is not used (the message stays).
fn quiet_display_probe() {
    #[cfg(unix)]
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt};
        // SAFETY: getuid has no preconditions and cannot fail.
        let uid = unsafe { libc::getuid() };
        let dir = std::env::temp_dir().join(format!("silentblock-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let private = std::fs::symlink_metadata(&dir)
            .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.mode() & 0o077 == 0);
        if private {
            // SAFETY: called in main before any thread exists, so nothing reads the
            // environment meanwhile.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
}
