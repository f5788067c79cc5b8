//! Shared helpers: the GPU backend shared by every GPU test, or a clear skip.

use std::sync::{Mutex, MutexGuard, OnceLock};

use silentblock::backend::gpu::{AdapterPolicy, GpuBackend, GpuContext, GpuOptions};

/// Set to 1 (CI does) to make a missing GPU adapter a failure instead of a skip.
pub const REQUIRE_GPU: &str = "SILENTBLOCK_REQUIRE_GPU";

static GPU: OnceLock<Option<Mutex<GpuBackend>>> = OnceLock::new();

/// The one GPU backend of this test run (pipelines compile once), locked for the caller, with
/// default options restored; None, with a message, where no adapter exists and
/// SILENTBLOCK_REQUIRE_GPU is not 1.
pub fn gpu(test: &str) -> Option<MutexGuard<'static, GpuBackend>> {
    let slot = GPU.get_or_init(|| match GpuContext::new(AdapterPolicy::AnyAdapter) {
        Ok(ctx) => Some(Mutex::new(GpuBackend::with_context(
            ctx,
            GpuOptions::default(),
        ))),
        Err(e) => {
            if std::env::var(REQUIRE_GPU).as_deref() == Ok("1") {
                panic!("{REQUIRE_GPU}=1 but no GPU adapter is available: {e}");
            }
            None
        }
    });
    match slot {
        Some(m) => {
            let mut g = m.lock().unwrap_or_else(|p| p.into_inner());
            g.options = GpuOptions::default();
            Some(g)
        }
        None => {
            eprintln!(
                "skipping {test}: no GPU adapter (install a Vulkan driver, e.g. mesa-vulkan-drivers; set {REQUIRE_GPU}=1 to fail instead)"
            );
            None
        }
    }
}
