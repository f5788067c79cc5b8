//! What the figures' tests share: a scratch directory, the PNG signature, a seeded generator.

use std::fs;
use std::path::PathBuf;

pub(super) const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

/// A fresh, empty directory under the system temp dir, removed on drop (kept when
/// `PLOTS_KEEP` is set, to look at the figures).
pub(super) struct TempDir(pub(super) PathBuf);

impl TempDir {
    /// `group` names the tests (e.g. "sweep"), `name` the one test.
    pub(super) fn new(group: &str, name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("silentblock-{group}-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }

    /// The names of the files in the directory, sorted.
    pub(super) fn files(&self) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    /// Asserts that the directory holds the files `paths` and nothing else (no temporary
    /// file left behind).
    pub(super) fn holds_only(&self, paths: &[PathBuf]) {
        let mut written = file_names(paths);
        written.sort();
        assert_eq!(self.files(), written, "no temporary file is left behind");
    }

    /// The text of the SVG file `name` in the directory.
    pub(super) fn svg(&self, name: &str) -> String {
        fs::read_to_string(self.0.join(name)).unwrap()
    }
}

/// The file names of `paths`, in order.
pub(super) fn file_names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var_os("PLOTS_KEEP").is_none() {
            let _ = fs::remove_dir_all(&self.0);
        }
    }
}

/// Deterministic uniform numbers in [0, 1) (xorshift64*).
pub(super) struct Rng(pub(super) u64);

impl Rng {
    pub(super) fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every file of `paths` is a PNG of `size` (width, height) pixels or a complete SVG.
pub(super) fn check_figure_files(paths: &[PathBuf], size: (u32, u32)) {
    for path in paths {
        let bytes = fs::read(path).unwrap();
        match path.extension().unwrap().to_str().unwrap() {
            "png" => {
                assert!(bytes.len() > 1000, "{}", path.display());
                assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display());
                // The header chunk: its width and height, big-endian.
                assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
                let at = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
                assert_eq!((at(16), at(20)), size, "{}", path.display());
            }
            _ => {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg"), "{}", path.display());
                assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
            }
        }
    }
}
