//! Links: a whole scenario in a URL fragment, `#v1=…`, so that a run can be sent to a colleague
//! and reproduced exactly (bit for bit, native and browser alike: see [`crate::fmath`]).
//!
//! Version 1 is the scenario's TOML ([`Scenario::to_toml_string`], whose floats are written as
//! the shortest decimal that reads back to the same bits), compressed with raw DEFLATE
//! (level 9) and written in unpadded URL-safe base64 (RFC 4648 §5). A preset's link is
//! typically 400–900 characters. A scenario whose arm is a URDF file (`[robot] urdf =
//! "my_arm.urdf"`, not a bundled arm) carries the file's text in its `[files]` table. The version prefix leaves room for another encoding later: a
//! link of a version this build does not know is refused with a message, never guessed at.

use base64::Engine as _;

use crate::{ConfigError, Scenario};

/// The version this build writes (and the only one it reads).
pub const VERSION: u32 = 1;

/// The base URL of links printed without `--base` (the local web build of `web/serve.sh`).
pub const DEFAULT_BASE: &str = "http://127.0.0.1:8080/";

/// Largest decompressed scenario a link may carry (a scenario is a few kB, with the URDF
/// file it names tens of kB; this refuses decompression bombs).
pub const MAX_SCENARIO_BYTES: usize = 2 * 1024 * 1024;

/// Why a link cannot be opened.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("the link has no scenario (expected a fragment starting with #v{VERSION}=)")]
    Missing,
    #[error("the link is of version {0}, which this Brazo does not read (it reads v{VERSION}); open it with a newer Brazo")]
    UnknownVersion(String),
    #[error("the link is damaged: it is not URL-safe base64 ({0}); was it cut short when copied?")]
    Base64(String),
    #[error(
        "the link is damaged: its data does not decompress ({0}); was it cut short when copied?"
    )]
    Inflate(String),
    #[error("the link's scenario is not UTF-8 text")]
    NotText,
    #[error("the link's scenario is invalid: {0}")]
    Scenario(#[from] ConfigError),
}

const B64: base64::engine::GeneralPurpose = base64::engine::general_purpose::URL_SAFE_NO_PAD;

/// The fragment (without `#`) that encodes `scenario`: `v1=…`.
///
/// # Errors
/// When the scenario does not serialise (it always does for a validated scenario).
pub fn encode_fragment(scenario: &Scenario) -> Result<String, ConfigError> {
    let toml = carried(scenario).to_toml_string()?;
    let packed = miniz_oxide::deflate::compress_to_vec(toml.as_bytes(), 9);
    Ok(format!("v{VERSION}={}", B64.encode(packed)))
}

/// The scenario a link carries: `scenario` with the URDF file its `[robot] urdf` names in
/// its `[files]` (a bundled arm's name needs none), so that the link opens where that file
/// is not (another machine, the browser) and runs the same arm, bit for bit.
///
/// A link leaves out `[binary_files]` (an arm's meshes, which only draw it: hundreds of
/// kilobytes to megabytes, more than an address holds): where the link opens, the arm's links
/// are drawn as capsules, and it runs the same.
fn carried(scenario: &Scenario) -> std::borrow::Cow<'_, Scenario> {
    if !scenario.binary_files.is_empty() {
        let mut sc = scenario.clone();
        sc.binary_files.clear();
        return match carried(&sc) {
            std::borrow::Cow::Owned(owned) => std::borrow::Cow::Owned(owned),
            std::borrow::Cow::Borrowed(_) => std::borrow::Cow::Owned(sc),
        };
    }
    match &scenario.robot.source {
        Some(src)
            if brazo_rbd::bundled(&src.name).is_none()
                && !scenario.files.contains_key(&src.name) =>
        {
            let mut sc = scenario.clone();
            sc.files.insert(src.name.clone(), src.text.to_string());
            std::borrow::Cow::Owned(sc)
        }
        _ => std::borrow::Cow::Borrowed(scenario),
    }
}

/// The whole link: `base` (its own fragment, if any, replaced) + `#v1=…`.
///
/// # Errors
/// As [`encode_fragment`].
pub fn encode_link(base: &str, scenario: &Scenario) -> Result<String, ConfigError> {
    let base = base.split('#').next().unwrap_or(base);
    Ok(format!("{base}#{}", encode_fragment(scenario)?))
}

/// The TOML text a link or fragment carries (`…#v1=…`, `#v1=…` or `v1=…`), not yet validated.
///
/// # Errors
/// A missing fragment, an unknown version, damaged data.
pub fn decode_toml(link: &str) -> Result<String, LinkError> {
    let fragment = match link.split_once('#') {
        Some((_, f)) => f,
        None => link,
    }
    .trim();
    let Some((version, data)) = fragment.split_once('=') else {
        return Err(LinkError::Missing);
    };
    let Some(number) = version.strip_prefix('v') else {
        return Err(LinkError::Missing);
    };
    if number != VERSION.to_string() {
        return Err(LinkError::UnknownVersion(number.to_string()));
    }
    let packed = B64
        .decode(data.trim_end_matches('='))
        .map_err(|e| LinkError::Base64(e.to_string()))?;
    let bytes = miniz_oxide::inflate::decompress_to_vec_with_limit(&packed, MAX_SCENARIO_BYTES)
        .map_err(|e| LinkError::Inflate(format!("{:?}", e.status)))?;
    String::from_utf8(bytes).map_err(|_| LinkError::NotText)
}

/// The scenario a link or fragment carries, validated as a scenario file is.
///
/// # Errors
/// As [`decode_toml`], and any scenario error (with its line and column in the carried TOML).
pub fn decode(link: &str) -> Result<Scenario, LinkError> {
    Ok(Scenario::from_toml_str(&decode_toml(link)?)?)
}
