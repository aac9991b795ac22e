//! Where a command's scenario comes from: a file, or a preset by name.

use anyhow::Context as _;

/// Reads and builds a scenario (once) from a file, or from the embedded presets by name.
///
/// A path that exists is always read as a file (and its read errors reported: not UTF-8, a
/// directory); only an argument that names no existing path and has no directory part means a
/// preset.
pub(crate) fn load_scenario(path: &std::path::Path) -> anyhow::Result<brazo_sim::Loaded> {
    let text = brazo_sim::presets::read_scenario_source(path)?;
    // The files a scenario names (`[robot] urdf`) are relative to it; a preset names none.
    let base = path.parent().filter(|_| path.is_file());
    brazo_sim::load_in(&text, base).with_context(|| format!("{}", path.display()))
}
