//! An independent recursive Newton–Euler inverse dynamics for serial chains of revolute
//! joints, written from the textbook algorithm (world-frame vectors), used to cross-check
//! the closed-form models: `τ = RNE(q, q̇, q̈)` gives `g = RNE(q, 0, 0)`,
//! `C q̇ = RNE(q, q̇, 0) − g` and column j of `M` = `RNE(q, 0, e_j) − g`.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// One link: joint axis in the parent link's frame, joint origin offset from the parent
/// joint (in the parent frame), centre of mass in this link's frame, mass and inertia about
/// the centre of mass (this link's frame).
#[derive(Clone, Debug)]
pub struct Link {
    pub axis: Vector3<f64>,
    pub offset: Vector3<f64>,
    pub com: Vector3<f64>,
    pub mass: f64,
    pub inertia: Matrix3<f64>,
}

/// Joint torques for `(q, dq, ddq)` with gravity `gravity` (world vector, e.g. (0, −9.81, 0)).
pub fn rne(links: &[Link], gravity: Vector3<f64>, q: &[f64], dq: &[f64], ddq: &[f64]) -> Vec<f64> {
    let n = links.len();
    let mut rot = vec![Matrix3::identity(); n];
    let mut p = vec![Vector3::zeros(); n];
    let mut z = vec![Vector3::zeros(); n];
    let mut w = vec![Vector3::zeros(); n];
    let mut wd = vec![Vector3::zeros(); n];
    let mut a = vec![Vector3::zeros(); n];
    let mut ac = vec![Vector3::zeros(); n];
    let mut c = vec![Vector3::zeros(); n];
    let (mut r_prev, mut p_prev, mut w_prev, mut wd_prev) = (
        Matrix3::identity(),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let mut a_prev = -gravity; // base acceleration trick for gravity
    for i in 0..n {
        let axis_world = r_prev * links[i].axis;
        let r_i = Rotation3::from_axis_angle(&Unit::new_normalize(axis_world), q[i]).into_inner()
            * r_prev;
        let p_i = p_prev + r_prev * links[i].offset;
        let w_i = w_prev + axis_world * dq[i];
        let wd_i = wd_prev + axis_world * ddq[i] + w_prev.cross(&(axis_world * dq[i]));
        let d = p_i - p_prev;
        let a_i = a_prev + wd_prev.cross(&d) + w_prev.cross(&w_prev.cross(&d));
        let c_i = p_i + r_i * links[i].com;
        let rc = c_i - p_i;
        ac[i] = a_i + wd_i.cross(&rc) + w_i.cross(&w_i.cross(&rc));
        rot[i] = r_i;
        p[i] = p_i;
        z[i] = axis_world;
        w[i] = w_i;
        wd[i] = wd_i;
        a[i] = a_i;
        c[i] = c_i;
        r_prev = r_i;
        p_prev = p_i;
        w_prev = w_i;
        wd_prev = wd_i;
        a_prev = a_i;
    }
    let mut tau = vec![0.0; n];
    let mut f_next = Vector3::zeros();
    let mut n_next = Vector3::zeros();
    let mut p_next = Vector3::zeros();
    for i in (0..n).rev() {
        let iw = rot[i] * links[i].inertia * rot[i].transpose();
        let f = ac[i] * links[i].mass;
        let moment = iw * wd[i] + w[i].cross(&(iw * w[i]));
        let f_i = f + f_next;
        let mut n_i = moment + (c[i] - p[i]).cross(&f) + n_next;
        if i + 1 < n {
            n_i += (p_next - p[i]).cross(&f_next);
        }
        tau[i] = n_i.dot(&z[i]);
        f_next = f_i;
        n_next = n_i;
        p_next = p[i];
    }
    tau
}

/// `(M, C q̇, g)` from RNE.
pub fn terms(
    links: &[Link],
    gravity: Vector3<f64>,
    q: &[f64],
    dq: &[f64],
) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let n = links.len();
    let zero = vec![0.0; n];
    let g = rne(links, gravity, q, &zero, &zero);
    let cq: Vec<f64> = rne(links, gravity, q, dq, &zero)
        .iter()
        .zip(&g)
        .map(|(a, b)| a - b)
        .collect();
    let mut m = vec![vec![0.0; n]; n];
    for j in 0..n {
        let mut e = zero.clone();
        e[j] = 1.0;
        let col = rne(links, gravity, q, &zero, &e);
        for i in 0..n {
            m[i][j] = col[i] - g[i];
        }
    }
    (m, cq, g)
}
