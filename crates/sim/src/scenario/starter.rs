//! A first scenario for an arm opened as a URDF file.

use brazo_rbd::{read_urdf, UrdfOptions};

use super::Scenario;
use crate::error::ConfigError;
use crate::urdf_arm::invalid;

impl Scenario {
    /// A first scenario for an arm the user opens as a URDF file (the app's Open… and drag and
    /// drop): its mimic joints locked, the file carried in the scenario (`[files]`, so that it saves and links whole), PD +
    /// gravity — stable for any positive gains with exact gravity compensation — from every joint
    /// at 0 to a set point 0.2 rad (or m) away, both inside the joints' position limits, with gains
    /// from the arm's own inertia at the start (`K_p = 100 M_ii`, `K_v = 20 M_ii`: about 10 rad/s,
    /// critically damped joint by joint), the file's effort limits as the motors', RK4 at 0.5 ms
    /// for 5 s.
    ///
    /// # Errors
    /// The file is not a URDF arm Brazo reads (the reader's message, with its line), or the
    /// scenario does not build.
    pub fn starter_for_urdf(file_name: &str, text: &str) -> Result<Scenario, ConfigError> {
        // A gripper's mimic fingers are held (Brazo does not simulate mimic joints).
        let lock = brazo_rbd::mimic_joints(text);
        let options = UrdfOptions {
            lock: lock.iter().map(|j| (j.clone(), 0.0)).collect(),
            ..UrdfOptions::default()
        };
        let urdf =
            read_urdf(text, &options).map_err(|e| invalid("urdf", format!("{file_name}: {e}")))?;
        let n = urdf.model.dof();
        // An empty range (`lower = upper = 0`, some exporters' placeholder) is no limit, as an
        // effort of 0 is.
        let inside = |v: f64, l: &brazo_rbd::JointLimits| match (l.lower, l.upper) {
            (Some(lo), Some(hi)) if lo < hi => v.clamp(lo, hi),
            _ => v,
        };
        let start: Vec<f64> = urdf.limits.iter().map(|l| inside(0.0, l)).collect();
        let target: Vec<f64> = start
            .iter()
            .zip(&urdf.limits)
            .map(|(&q, l)| inside(q + 0.2, l))
            .collect();
        let m = urdf.model.mass_matrix(&start);
        let diag: Vec<f64> = (0..n).map(|i| m[i * n + i].max(1e-6)).collect();
        let list = |v: &[f64]| {
            let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            format!("[{}]", items.join(", "))
        };
        let scaled = |k: f64| diag.iter().map(|d| k * d).collect::<Vec<_>>();
        let quoted = |s: &str| toml::Value::String(s.to_string()).to_string();
        let toml = format!(
            "name = {}\ndescription = {}\nduration_s = 5.0\n[robot]\nmodel = \"urdf\"\nurdf = {}\n\
             lock = [{}]\n[initial]\nq_rad = {}\n[reference]\nkind = \"setpoint\"\nq0_rad = {}\n[controller]\n\
             kind = \"pd_gravity\"\nkp = {}\nkv = {}\n[integrator]\nkind = \"rk4\"\nstep_s = 5e-4\n\
             [control]\ntorque_limit_nm = \"robot\"\n[files]\n{} = {}\n",
            quoted(&format!("{} ({file_name}): PD + gravity", urdf.name)),
            quoted(&format!(
                "{n} joints read from {file_name}; PD + gravity to a set point 0.2 rad from the \
                 start, gains from the arm's inertia (Kp = 100 M_ii, Kv = 20 M_ii)"
            )),
            quoted(file_name),
            lock.iter().map(|j| quoted(j)).collect::<Vec<_>>().join(", "),
            list(&start),
            list(&target),
            list(&scaled(100.0)),
            list(&scaled(20.0)),
            quoted(file_name),
            quoted(text),
        );
        Scenario::from_toml_str(&toml)
    }
}
