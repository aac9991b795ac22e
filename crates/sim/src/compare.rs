//! Comparisons and scans: several runs side by side, and one parameter varied.
//!
//! A **comparison file** is a TOML file with a `[compare]` table; the rest of the file, when
//! present, is the base scenario (any scenario keys). Its runs are either listed, each from
//! the base, a preset or another file, with dotted-key overrides:
//! ```toml
//! [compare]
//! title = "Seed 000, Tables 4-5: laws (19), (23) and sliding mode from the same start"
//! [[compare.run]]
//! label = "(19)"
//! scenario = "seed000_table45_ctrl19"       # a preset name or a file (relative to this one)
//! [[compare.run]]
//! label = "(19), alpha = 2.9"
//! scenario = "seed000_table45_ctrl19"
//! set = { "controller.alpha" = 2.9 }        # dotted scenario keys
//! ```
//! or generated from the base by one key and its values:
//! ```toml
//! [compare]
//! base = "seed000_ic_sweep_ctrl19"          # or: the scenario keys in this file
//! vary = "initial.q_deg"
//! values = [[60.0, -60.0], [30.0, 30.0], [-45.0, 90.0]]
//! labels = ["A", "B", "C"]                  # optional
//! ```
//! A run's `scenario` may also be the scenario itself, an inline table of scenario keys
//! (what [`Comparison::to_toml_string`] writes, so that a saved comparison needs no other file):
//! ```toml
//! [[compare.run]]
//! label = "retuned"
//! [compare.run.scenario]
//! duration_s = 5.0
//! [compare.run.scenario.robot]
//! model = "planar2"
//! ```
//! A **scan** sets one dotted key to each of a list of numbers ([`set_key`]); both feed the
//! same per-joint metrics ([`crate::metrics::METRIC_COLUMNS`]).

use serde::Deserialize;

use crate::error::{ConfigError, SimError};
use crate::fmath;
use crate::metrics::MetricsReport;
use crate::params::{self, ParamSpec};
use crate::scenario::{Scenario, INITIAL_PARAMS, RUN_PARAMS};
use crate::session::Session;

/// Most runs one comparison holds (eight colours tell apart on every view).
pub const MAX_RUNS: usize = 8;

/// One run of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareRun {
    /// Legend text.
    pub label: String,
    /// The scenario, validated.
    pub scenario: Scenario,
}

/// A set of runs to show side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// Title.
    pub title: String,
    /// What it reproduces, what to look at.
    pub description: Option<String>,
    /// The runs (1 to [`MAX_RUNS`]).
    pub runs: Vec<CompareRun>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CompareTable {
    #[serde(default)]
    title: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    base: Option<String>,
    #[serde(default)]
    vary: Option<String>,
    #[serde(default)]
    values: Vec<toml::Value>,
    #[serde(default)]
    labels: Vec<String>,
    #[serde(default)]
    run: Vec<RunTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunTable {
    #[serde(default)]
    label: Option<String>,
    /// A preset name or a file (a string), or the scenario's keys (a table).
    #[serde(default)]
    scenario: Option<toml::Value>,
    #[serde(default)]
    set: toml::Table,
}

impl Comparison {
    /// The comparison as a self-contained comparison file: its title, description and every
    /// run with its label and its whole scenario inline (`[compare.run.scenario]`), which
    /// [`parse_comparison`] reads back to the same runs. An arm's meshes (`[binary_files]`)
    /// are left out: they only draw it, and every run would carry them again.
    ///
    /// # Errors
    /// A scenario that does not serialise (not expected for a validated one).
    pub fn to_toml_string(&self) -> Result<String, ConfigError> {
        // Each scenario's own TOML with its table headers moved under the run: the web build
        // then links no serialiser of TOML tables (7 kB of gzipped wasm).
        let mut out = format!(
            "# A Brazo comparison: {} runs, each with its whole scenario (brazo compare FILE, or Open in the app).\n\
             [compare]\ntitle = {}\n",
            self.runs.len(),
            basic_string(&self.title)
        );
        if let Some(d) = &self.description {
            out.push_str(&format!("description = {}\n", basic_string(d)));
        }
        for r in &self.runs {
            out.push_str(&format!(
                "\n[[compare.run]]\nlabel = {}\n\n[compare.run.scenario]\n",
                basic_string(&r.label)
            ));
            let mut in_multiline = false;
            for line in r.scenario.to_toml_string_for_running()?.lines() {
                let header = !in_multiline && line.starts_with('[');
                if (line.matches("\"\"\"").count() + line.matches("\'\'\'").count()) % 2 == 1 {
                    in_multiline = !in_multiline;
                }
                match (header, line.strip_prefix("[[")) {
                    (true, Some(rest)) => out.push_str(&format!("[[compare.run.scenario.{rest}\n")),
                    (true, None) => {
                        out.push_str(&format!("[compare.run.scenario.{}\n", &line[1..]))
                    }
                    (false, _) => {
                        out.push_str(line);
                        out.push('\n');
                    }
                }
            }
        }
        // What was written must read back to these runs: a file that would not is an error,
        // never a silently different comparison.
        let back = parse_comparison(&out, &|name| {
            Err(invalid(
                "scenario",
                format!("{name}: a saved comparison names no file"),
            ))
        })?;
        if back != *self {
            return Err(ConfigError::Parse(
                "the comparison did not read back to the same runs; not saved".into(),
            ));
        }
        Ok(out)
    }
}

/// `s` as a TOML basic string (quoted, escaped).
fn basic_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Whether a TOML text is a comparison file (has a top-level `[compare]` table).
pub fn is_comparison(src: &str) -> bool {
    src.parse::<toml::Table>()
        .is_ok_and(|t| t.get("compare").is_some_and(toml::Value::is_table))
}

fn invalid(key: &str, message: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        message: message.into(),
    }
}

/// Prefixes an error with the run it belongs to.
fn in_run(label: &str, e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Parse(m) => ConfigError::Parse(format!("run \"{label}\": {m}")),
        other => invalid(&format!("run \"{label}\""), other.to_string()),
    }
}

/// Parses a comparison file. `resolve` turns a `scenario`/`base` entry (preset name or path)
/// into TOML text. Every run is validated (and its errors name the run and the key). The
/// files a run names (`[robot] urdf`) are its own (`[files]`) or bundled arms; see
/// [`parse_comparison_in`] for a comparison read from a folder.
pub fn parse_comparison(
    src: &str,
    resolve: &dyn Fn(&str) -> Result<String, ConfigError>,
) -> Result<Comparison, ConfigError> {
    parse_comparison_in(src, None, &|name| resolve(name).map(|text| (text, None)))
}

/// A scenario's text and the folder the files it names are read from (`None`: it names only
/// its own `[files]` and bundled arms).
pub type Resolved = (String, Option<std::path::PathBuf>);

/// [`parse_comparison`] for a comparison file in the folder `dir`: the files its own scenario
/// keys and inline runs name (`[robot] urdf = "arm.urdf"`) are read from `dir`, and those of a
/// run's scenario file from that file's folder, which `resolve` gives beside its text.
pub fn parse_comparison_in(
    src: &str,
    dir: Option<&std::path::Path>,
    resolve: &dyn Fn(&str) -> Result<Resolved, ConfigError>,
) -> Result<Comparison, ConfigError> {
    let spans = crate::spans::SpanIndex::parse(src)?;
    let mut table: toml::Table = src.parse().map_err(|e| crate::spans::toml_error(src, &e))?;
    let compare = table
        .remove("compare")
        .ok_or_else(|| invalid("compare", "a comparison file needs a [compare] table"))?;
    let compare: CompareTable = compare
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::Parse(format!("[compare]: {}", e.message())))?;
    let own_base = if table.is_empty() {
        None
    } else {
        let mut sc: Scenario = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse(e.message().to_string()))?;
        sc.read_files(dir).map_err(|e| spans.locate(e))?;
        sc.validate().map_err(|e| spans.locate(e))?;
        Some(sc)
    };
    let load = |name: &str| load_scenario(resolve, name);
    let base = match (&compare.base, own_base) {
        (Some(_), Some(_)) => {
            return Err(invalid(
                "compare.base",
                "give either compare.base or the scenario keys in this file, not both",
            ))
        }
        (Some(name), None) => Some(load(name)?),
        (None, own) => own,
    };
    let runs = match &compare.vary {
        Some(key) => varied_runs(&compare, key, base.as_ref())?,
        None => listed_runs(&compare, base.as_ref(), dir, &load)?,
    };
    if runs.is_empty() {
        return Err(invalid(
            "compare",
            "no runs: add [[compare.run]] entries or compare.vary with values",
        ));
    }
    if runs.len() > MAX_RUNS {
        return Err(invalid(
            "compare",
            format!("{} runs; a comparison holds at most {MAX_RUNS}", runs.len()),
        ));
    }
    let title = compare
        .title
        .or_else(|| base.as_ref().map(|b| b.name.clone()))
        .unwrap_or_else(|| "comparison".into());
    Ok(Comparison {
        title,
        description: compare.description,
        runs,
    })
}

/// A run's named scenario (a preset or a file, by `resolve`): a scenario, not a comparison.
fn load_scenario(
    resolve: &dyn Fn(&str) -> Result<Resolved, ConfigError>,
    name: &str,
) -> Result<Scenario, ConfigError> {
    let (text, dir) = resolve(name)?;
    if is_comparison(&text) {
        return Err(invalid(
            "compare",
            format!("{name} is a comparison; a run needs a scenario"),
        ));
    }
    Scenario::from_toml_str_in(&text, dir.as_deref())
        .map_err(|e| invalid(&format!("scenario \"{name}\""), e.to_string()))
}

/// The runs of `compare.vary = key` over `compare.values` on `base`.
fn varied_runs(
    compare: &CompareTable,
    key: &str,
    base: Option<&Scenario>,
) -> Result<Vec<CompareRun>, ConfigError> {
    let mut runs = Vec::new();
    if !compare.run.is_empty() {
        return Err(invalid(
            "compare.vary",
            "give either compare.vary with values or [[compare.run]] entries, not both",
        ));
    }
    let base = base.ok_or_else(|| {
        invalid(
            "compare.vary",
            "needs a base scenario (compare.base or scenario keys in this file)",
        )
    })?;
    if compare.values.is_empty() {
        return Err(invalid("compare.values", "list the values of compare.vary"));
    }
    if !compare.labels.is_empty() && compare.labels.len() != compare.values.len() {
        return Err(invalid(
            "compare.labels",
            format!(
                "{} labels for {} values",
                compare.labels.len(),
                compare.values.len()
            ),
        ));
    }
    for (i, v) in compare.values.iter().enumerate() {
        let label = compare
            .labels
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("{key} = {v}"));
        let sc = set_key(base, key, v.clone()).map_err(|e| in_run(&label, e))?;
        runs.push(CompareRun {
            label,
            scenario: sc,
        });
    }
    Ok(runs)
}

/// The runs of the `[[compare.run]]` entries, each from its scenario (or `base`) with its
/// `set` keys.
fn listed_runs(
    compare: &CompareTable,
    base: Option<&Scenario>,
    dir: Option<&std::path::Path>,
    load: &dyn Fn(&str) -> Result<Scenario, ConfigError>,
) -> Result<Vec<CompareRun>, ConfigError> {
    let mut runs = Vec::new();
    for (i, r) in compare.run.iter().enumerate() {
        let from = match &r.scenario {
            Some(toml::Value::String(name)) => load(name)?,
            Some(toml::Value::Table(keys)) => inline_scenario(keys, dir)
                .map_err(|e| in_run(r.label.as_deref().unwrap_or(&format!("run {}", i + 1)), e))?,
            Some(other) => {
                return Err(invalid(
                    &format!("compare.run[{i}].scenario"),
                    format!(
                        "must be a preset name, a file or a table of scenario keys (found: {})",
                        other.type_str()
                    ),
                ))
            }
            None => base.cloned().ok_or_else(|| {
                invalid(
                    &format!("compare.run[{i}].scenario"),
                    "names no scenario and the file has no base",
                )
            })?,
        };
        let label = r.label.clone().unwrap_or_else(|| {
            if from.name.is_empty() {
                format!("run {}", i + 1)
            } else {
                from.name.clone()
            }
        });
        let mut sc = from;
        for (key, value) in &r.set {
            sc = set_key(&sc, key, value.clone()).map_err(|e| in_run(&label, e))?;
        }
        runs.push(CompareRun {
            label,
            scenario: sc,
        });
    }
    Ok(runs)
}

/// A run's inline `[compare.run.scenario]` table: the scenario, validated.
fn inline_scenario(
    keys: &toml::Table,
    dir: Option<&std::path::Path>,
) -> Result<Scenario, ConfigError> {
    let mut sc: Scenario = toml::Value::Table(keys.clone())
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::Parse(format!("scenario: {}", e.message())))?;
    sc.read_files(dir)?;
    sc.validate()?;
    Ok(sc)
}

/// Parses a comparison whose `scenario`/`base` entries name embedded presets only (what the
/// browser can open, and what the compare presets hold).
///
/// # Errors
/// A malformed comparison, or a run naming no preset.
pub fn comparison_from_presets(src: &str) -> Result<Comparison, ConfigError> {
    parse_comparison(src, &|name| {
        crate::presets::preset(name)
            .map(str::to_string)
            .ok_or_else(|| invalid("scenario", format!("{name}: no preset of that name")))
    })
}

/// The runs of the files named on a command line: each a comparison file (all its runs;
/// its `scenario`/`base` entries are files relative to its folder when they exist, else preset
/// names) or a scenario (one run, labelled by its name, else its path). The title joins the
/// comparisons' titles. No limit on the number of runs (a viewer applies [`MAX_RUNS`]).
///
/// # Errors
/// A file that cannot be read, parsed or validated, named in the message.
#[cfg(not(target_arch = "wasm32"))]
pub fn comparison_from_files(files: &[std::path::PathBuf]) -> Result<Comparison, String> {
    use crate::presets::read_scenario_source;
    let mut runs = Vec::new();
    let mut titles = Vec::new();
    let mut description = None;
    for file in files {
        let text = read_scenario_source(file).map_err(|e| e.to_string())?;
        if is_comparison(&text) {
            let dir = file
                .parent()
                .map(std::path::Path::to_path_buf)
                .unwrap_or_default();
            let resolve = |name: &str| -> Result<Resolved, ConfigError> {
                let p = std::path::Path::new(name);
                let near = dir.join(p);
                let target = if near.exists() { near.as_path() } else { p };
                let text =
                    read_scenario_source(target).map_err(|e| invalid("scenario", e.to_string()))?;
                // A file's own files beside it; a preset's are bundled.
                let folder = target
                    .exists()
                    .then(|| target.parent().map(std::path::Path::to_path_buf))
                    .flatten();
                Ok((text, folder))
            };
            let c = parse_comparison_in(&text, Some(&dir), &resolve)
                .map_err(|e| format!("{}: {e}", file.display()))?;
            titles.push(c.title);
            description = description.or(c.description);
            runs.extend(c.runs);
        } else {
            let l = crate::load_in(&text, file.parent().filter(|_| file.exists()))
                .map_err(|e| format!("{}: {e}", file.display()))?;
            let label = if l.scenario.name.is_empty() {
                file.display().to_string()
            } else {
                l.scenario.name.clone()
            };
            runs.push(CompareRun {
                label,
                scenario: l.scenario,
            });
        }
    }
    if runs.is_empty() {
        return Err("no runs: name at least one scenario or comparison".into());
    }
    Ok(Comparison {
        title: titles.join("; "),
        description,
        runs,
    })
}

/// The declaration of a dotted key in `scenario` (its section's declarations as they apply
/// to the scenario's robot, reference and law), when it is a declared parameter.
pub fn declaration(scenario: &Scenario, key: &str) -> Option<ParamSpec> {
    if let Some(name) = key.strip_prefix(USER_PARAM) {
        // A parameter the law's text declares: its range as declared.
        let p = scenario.controller.param.get(name)?;
        let shape = match p.value {
            params::ParamValue::List(_) => params::Shape::PerJoint,
            _ => params::Shape::Scalar,
        };
        return Some(ParamSpec::new(
            "value",
            "",
            shape,
            params::Range::closed(
                p.min.unwrap_or(f64::NEG_INFINITY),
                p.max.unwrap_or(f64::INFINITY),
            ),
            params::DefaultRule::Unset,
            "a parameter the law's text declares ([controller.param.NAME])",
        ));
    }
    let (section, name) = key.rsplit_once('.').unwrap_or(("", key));
    let specs: &[ParamSpec] = match section {
        "initial" => INITIAL_PARAMS,
        "robot" => scenario.robot.model.params(),
        "reference" => scenario.reference.kind.params(),
        "controller" => scenario.controller.kind.params(),
        "plant" => crate::perturb::PLANT_PARAMS,
        "disturbance" => crate::perturb::DISTURBANCE_PARAMS,
        "sensor_noise" => crate::perturb::SENSOR_NOISE_PARAMS,
        _ => {
            return RUN_PARAMS
                .iter()
                .find(|(s, spec)| *s == section && spec.names(name))
                .map(|(_, spec)| *spec)
        }
    };
    params::find(specs, name).copied()
}

/// The scenario with the dotted `key` (`controller.k`, `control.period_s`, `plant.payload_kg`,
/// `duration_s`, `controller.kind`…) set to `value`, validated. Setting one spelling of a
/// parameter drops its other spelling (`initial.q_deg` replaces `initial.q_rad`). A number
/// for a per-joint parameter applies to every joint.
pub fn set_key(
    scenario: &Scenario,
    key: &str,
    value: toml::Value,
) -> Result<Scenario, ConfigError> {
    if let Some(name) = key.strip_prefix(USER_PARAM) {
        return set_user_param(scenario, key, name, &value);
    }
    let (section, name) = match key.split_once('.') {
        Some((s, n)) if !n.contains('.') => (Some(s), n),
        None => (None, key),
        Some(_) => return Err(invalid(key, "a key is `section.name` or a top-level name")),
    };
    let mut table = toml::Table::try_from(scenario)
        .map_err(|e| ConfigError::Parse(format!("cannot serialise the scenario: {e}")))?;
    let target = match section {
        None => &mut table,
        Some(s) => {
            let entry = table
                .entry(s.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            entry
                .as_table_mut()
                .ok_or_else(|| invalid(key, format!("`{s}` is not a section")))?
        }
    };
    if let Some(spec) = declaration(scenario, key) {
        target.remove(spec.key);
        if let Some(alt) = spec.alt {
            target.remove(alt.key);
        }
    }
    target.insert(name.to_string(), value);
    let mut sc: Scenario = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| invalid(key, e.message().to_string()))?;
    // What the table does not hold: the arm's URDF text (and meshes) as the scenario read
    // it, the same unless the key names another arm — then read as a scenario reads it.
    if matches!(key, "robot.urdf" | "robot.model") {
        sc.read_files(None)?;
    } else {
        sc.robot.source.clone_from(&scenario.robot.source);
    }
    sc.validate()?;
    Ok(sc)
}

/// The prefix of the keys of a law written as text's own parameters (`controller.param.kp`).
pub const USER_PARAM: &str = "controller.param.";

/// [`set_key`] of `controller.param.NAME`: a number sets every joint's value (a list stays a
/// list), an array one a joint; within the declared `[min, max]`.
fn set_user_param(
    scenario: &Scenario,
    key: &str,
    name: &str,
    value: &toml::Value,
) -> Result<Scenario, ConfigError> {
    let mut sc = scenario.clone();
    let declared: Vec<String> = sc.controller.param.keys().cloned().collect();
    let p = sc.controller.param.get_mut(name).ok_or_else(|| {
        invalid(
            key,
            if declared.is_empty() {
                "the law declares no parameters ([controller.param.NAME] with kind = \"custom\")"
                    .to_string()
            } else {
                format!(
                    "the law declares no `{name}`; it declares {}",
                    declared.join(", ")
                )
            },
        )
    })?;
    let number = |v: &toml::Value| match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    let values: Vec<f64> = match value {
        toml::Value::Array(a) => a
            .iter()
            .map(number)
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| invalid(key, "a number or a list of numbers"))?,
        v => vec![number(v).ok_or_else(|| invalid(key, "a number or a list of numbers"))?],
    };
    let (lo, hi) = (
        p.min.unwrap_or(f64::NEG_INFINITY),
        p.max.unwrap_or(f64::INFINITY),
    );
    if let Some(v) = values.iter().find(|v| !(**v >= lo && **v <= hi)) {
        return Err(ConfigError::OutOfRange {
            key: key.to_string(),
            value: *v,
            expected: format!("[{lo}, {hi}], as declared"),
            location: String::new(),
        });
    }
    p.value = match (&p.value, values.as_slice()) {
        (params::ParamValue::List(l), [one]) => params::ParamValue::List(vec![*one; l.len()]),
        (_, [one]) => params::ParamValue::Number(*one),
        (_, v) => params::ParamValue::List(v.to_vec()),
    };
    sc.validate()?;
    Ok(sc)
}

/// The number a dotted key has in `scenario` (canonical unit; the first joint's of a
/// per-joint parameter; its default when unset), if it is a numeric parameter.
pub fn current_number(scenario: &Scenario, key: &str) -> Option<f64> {
    if let Some(name) = key.strip_prefix(USER_PARAM) {
        return match &scenario.controller.param.get(name)?.value {
            params::ParamValue::Number(x) => Some(*x),
            params::ParamValue::List(l) => l.first().copied(),
            _ => None,
        };
    }
    let spec = declaration(scenario, key)?;
    let section = key.rsplit_once('.').map_or("", |(s, _)| s);
    let table = toml::Table::try_from(scenario).ok()?;
    let t = if section.is_empty() {
        Some(&table)
    } else {
        table.get(section).and_then(toml::Value::as_table)
    };
    let first = |v: &toml::Value| -> Option<f64> {
        match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Array(a) => a.first().and_then(|x| match x {
                toml::Value::Float(x) => Some(*x),
                toml::Value::Integer(i) => Some(*i as f64),
                toml::Value::Array(row) => row.first().and_then(toml::Value::as_float),
                _ => None,
            }),
            _ => None,
        }
    };
    let written = t.and_then(|t| {
        t.get(spec.key).and_then(first).or_else(|| {
            spec.alt
                .and_then(|a| t.get(a.key).and_then(first).map(|v| v * a.scale))
        })
    });
    written.or(match spec.default {
        params::DefaultRule::Value(v) => Some(v),
        _ => None,
    })
}

/// [`set_key`] with a number (what `brazo scan` and the app's scan set).
pub fn set_number(scenario: &Scenario, key: &str, value: f64) -> Result<Scenario, ConfigError> {
    set_key(scenario, key, toml::Value::Float(value))
}

/// What one run gave: its metrics up to the end (or up to where it diverged), and the error.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Metrics over what was simulated.
    pub report: MetricsReport,
    /// Why it stopped early, if it did.
    pub error: Option<SimError>,
}

impl RunOutcome {
    /// `"ok"`, or the error in one line.
    pub fn status(&self) -> String {
        match &self.error {
            None => "ok".into(),
            Some(e) => e
                .to_string()
                .lines()
                .next()
                .unwrap_or("diverged")
                .to_string(),
        }
    }
}

/// Builds and runs a scenario to its end (or to a failure); the metrics cover what ran.
pub fn run_outcome(scenario: &Scenario) -> Result<RunOutcome, ConfigError> {
    let mut session = Session::new(scenario)?.with_lyapunov_metric();
    let error = session.run_to_end().err();
    Ok(RunOutcome {
        report: session.metrics(),
        error,
    })
}

/// `n` evenly spaced values from `lo` to `hi` inclusive (`n ≥ 1`; one value is `lo`).
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => (0..n)
            .map(|i| {
                if i == n - 1 {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// Formats an optional metric for a table shown to a person: 4 significant digits, `-` when
/// undefined (the CLI's and the app's comparison tables).
pub fn short_number(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(0.0) => "0".into(),
        Some(x) if (1e-3..1e5).contains(&x.abs()) => {
            let digits = (3 - fmath::log10(x.abs()).floor() as i32).max(0) as usize;
            format!("{x:.digits$}")
        }
        Some(x) => format!("{x:.3e}"),
    }
}

/// Formats an optional metric for a CSV cell (shortest round trip; empty when undefined).
pub fn cell(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}
