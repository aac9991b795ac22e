//! What the app keeps between starts and what it opens from outside: the setup kept in
//! eframe's storage (the scenario, the preset it came from, and the comparison when compare
//! mode was on; `localStorage` in the browser) and links.

use crate::{default_scenario, BrazoApp};

/// Storage key of the setup kept between starts (the scenario TOML; the selected run's in
/// compare mode).
pub const STORAGE_SCENARIO: &str = "brazo.scenario";
/// The most mesh bytes (`[binary_files]`) the kept setup carries; larger, they are left out.
const KEPT_MESH_BYTES: usize = 1 << 20;
/// Storage key of the preset that setup came from.
pub const STORAGE_ORIGIN: &str = "brazo.origin_preset";
/// Storage key of the comparison kept between starts: a self-contained comparison file (every
/// run's whole scenario inline, the selected run first), or empty outside compare mode.
pub const STORAGE_COMPARISON: &str = "brazo.comparison";

/// A kept comparison file read back: self-contained, so it names no file or preset.
fn restored_comparison(text: &str) -> Result<brazo_sim::compare::Comparison, String> {
    brazo_sim::compare::parse_comparison(text, &|name| {
        Err(brazo_sim::ConfigError::Invalid {
            key: "scenario".into(),
            message: format!("{name}: a kept comparison names no file"),
        })
    })
    .map_err(|e| e.to_string())
}

impl BrazoApp {
    /// Loads the setup kept by the last session, if any: the comparison, when one was open,
    /// else the scenario. A setup that no longer reads (an older Brazo's keys) is reported in
    /// the banner and the current scenario stays.
    pub fn restore(&mut self, storage: &dyn eframe::Storage) {
        if let Some(i) = storage
            .get_string(STORAGE_ORIGIN)
            .and_then(|name| brazo_sim::presets::PRESETS.iter().position(|p| p.0 == name))
        {
            self.origin_preset = Some(i);
        }
        if let Some(text) = storage
            .get_string(STORAGE_COMPARISON)
            .filter(|t| !t.is_empty())
        {
            match restored_comparison(&text).and_then(|c| self.open_comparison(c)) {
                Ok(()) => return,
                Err(e) => {
                    self.banner = Some(format!(
                        "The comparison kept from the last session could not be opened ({e}); its selected run is loaded alone."
                    ));
                }
            }
        }
        let Some(text) = storage.get_string(STORAGE_SCENARIO) else {
            return;
        };
        match brazo_sim::load(&text) {
            Ok(l) => {
                let origin = self.origin_preset;
                if self.load_scenario(l.scenario) {
                    self.origin_preset = self.controls.preset.or(origin);
                }
            }
            Err(e) => {
                self.banner = Some(format!(
                    "The setup kept from the last session could not be read ({e}); the default preset is loaded."
                ));
            }
        }
    }

    /// Opens the scenario a link (or bare fragment) carries; a broken link or one of an unknown
    /// version shows why in the banner and loads the default preset. Returns whether the link
    /// was opened.
    pub fn open_link(&mut self, link: &str) -> bool {
        let opened = brazo_sim::link::decode(link).map_err(|e| e.to_string());
        let result = opened.and_then(|sc| {
            if self.load_scenario(sc) {
                Ok(())
            } else {
                Err(self.runner.config_error.take().unwrap_or_default())
            }
        });
        match result {
            Ok(()) => {
                self.banner = None;
                true
            }
            Err(e) => {
                self.banner = Some(format!(
                    "This link could not be opened: {e}\nThe default preset is loaded instead."
                ));
                if let Ok(sc) = default_scenario() {
                    self.load_scenario(sc);
                }
                false
            }
        }
    }

    /// The link that reproduces the current run, under `base`.
    ///
    /// # Errors
    /// When the scenario does not serialise.
    pub fn link(&self, base: &str) -> Result<String, String> {
        brazo_sim::link::encode_link(base, self.runner.scenario()).map_err(|e| e.to_string())
    }

    /// Keeps the setup for the next start (eframe's `save`): the scenario, its preset and, in
    /// compare mode, the whole comparison. Nothing when [`BrazoApp::persist`] is off.
    pub fn keep(&self, storage: &mut dyn eframe::Storage) {
        if !self.persist {
            return;
        }
        // An arm's meshes are kept while small: a browser's storage holds a few megabytes, and
        // the setup is written every half minute (the arm is then restored with capsules).
        let sc = self.runner.scenario();
        let text = if sc.binary_bytes() <= KEPT_MESH_BYTES {
            sc.to_toml_string()
        } else {
            sc.to_toml_string_for_running()
        };
        match text {
            Ok(t) => storage.set_string(STORAGE_SCENARIO, t),
            Err(e) => log::warn!("brazo: the setup is not kept: {e}"),
        }
        let comparison = match &self.compare {
            None => String::new(),
            Some(c) => match c.comparison(&self.runner).to_toml_string() {
                Ok(t) => t,
                Err(e) => {
                    log::warn!("brazo: the comparison is not kept: {e}");
                    String::new()
                }
            },
        };
        storage.set_string(STORAGE_COMPARISON, comparison);
        let origin = self
            .origin_preset
            .and_then(|i| brazo_sim::presets::PRESETS.get(i))
            .map_or("", |p| p.0);
        storage.set_string(STORAGE_ORIGIN, origin.to_string());
    }

    /// The browser's address bar, each frame: a link pasted into the same tab changes only
    /// the fragment (no reload), and is opened; a page opened from a link keeps its address
    /// a link to what it shows: after an edit (or a broken link's default) the fragment
    /// follows, so a reload or a copy of the address bar reproduces the current setup.
    #[cfg(target_arch = "wasm32")]
    pub(crate) fn follow_address_bar(&mut self) {
        let hash = crate::browser::location_hash();
        if hash != self.last_hash {
            self.last_hash = hash.clone();
            if !hash.is_empty() {
                self.open_link(&hash);
            }
        }
        if !self.last_hash.is_empty()
            && self.linked_scenario.as_ref() != Some(self.runner.scenario())
        {
            self.linked_scenario = Some(self.runner.scenario().clone());
            if let Ok(fragment) = brazo_sim::link::encode_fragment(self.runner.scenario()) {
                if fragment != self.last_hash {
                    crate::browser::replace_hash(&fragment);
                    self.last_hash = fragment;
                }
            }
        }
    }
}
