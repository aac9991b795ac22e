//! Where a command's scenario comes from: a file, or a preset by name.

use anyhow::Context as _;

/// Reads and builds a scenario (once) from a file, or from the embedded presets by name.
///
/// A path that exists is always read as a file (and its read errors reported: not UTF-8, a
/// directory); only an argument that names no existing path and has no directory part means a
/// preset.
pub(crate) fn load_scenario(path: &std::path::Path) -> anyhow::Result<brazo_sim::Loaded> {
    let text = brazo_sim::presets::read_scenario_source(path)?;
    brazo_sim::load(&text).with_context(|| format!("{}", path.display()))
}
