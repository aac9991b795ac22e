//! Level sets of a function sampled on a grid (marching squares), as line segments: the
//! Lyapunov function's level curves on the phase plane.

/// Segments `[a, b]` (world coordinates) where `f = level`, from samples `values[j][i]` of
/// `f(x0 + i·dx, y0 + j·dy)` on an `nx × ny` grid (cells with a non-finite corner are skipped).
pub fn level_segments(
    values: &[Vec<f64>],
    origin: [f64; 2],
    step: [f64; 2],
    level: f64,
) -> Vec<[[f64; 2]; 2]> {
    let mut out = Vec::new();
    let ny = values.len();
    for j in 0..ny.saturating_sub(1) {
        let nx = values[j].len().min(values[j + 1].len());
        for i in 0..nx.saturating_sub(1) {
            // Corners counter-clockwise from the bottom left.
            let c = [
                values[j][i],
                values[j][i + 1],
                values[j + 1][i + 1],
                values[j + 1][i],
            ];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let p = |k: usize| -> [f64; 2] {
                let (di, dj) = [(0, 0), (1, 0), (1, 1), (0, 1)][k];
                [
                    origin[0] + (i + di) as f64 * step[0],
                    origin[1] + (j + dj) as f64 * step[1],
                ]
            };
            // Crossing points on the four edges (k, k+1).
            let mut cross: Vec<[f64; 2]> = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (c[k] - level, c[(k + 1) % 4] - level);
                if (a < 0.0) != (b < 0.0) {
                    let t = a / (a - b);
                    let (pa, pb) = (p(k), p((k + 1) % 4));
                    cross.push([pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])]);
                }
            }
            match cross.len() {
                2 => out.push([cross[0], cross[1]]),
                // A saddle: pair the crossings by the centre's side.
                4 => {
                    let centre = c.iter().sum::<f64>() / 4.0 - level;
                    if (centre < 0.0) == (c[0] - level < 0.0) {
                        out.push([cross[0], cross[3]]);
                        out.push([cross[1], cross[2]]);
                    } else {
                        out.push([cross[0], cross[1]]);
                        out.push([cross[2], cross[3]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_set_of_a_paraboloid_is_a_circle() {
        let n = 41;
        let (x0, d) = (-2.0, 0.1);
        let values: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                (0..n)
                    .map(|i| {
                        let (x, y) = (x0 + i as f64 * d, x0 + j as f64 * d);
                        x * x + y * y
                    })
                    .collect()
            })
            .collect();
        let segs = level_segments(&values, [x0, x0], [d, d], 1.0);
        assert!(segs.len() > 40, "{} segments", segs.len());
        for s in &segs {
            for p in s {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                assert!((r - 1.0).abs() < 0.01, "point at radius {r}");
            }
        }
        // The segments close up: total length ≈ 2π.
        let len: f64 = segs
            .iter()
            .map(|s| (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]))
            .sum();
        assert!(
            (len - 2.0 * std::f64::consts::PI).abs() < 0.02,
            "length {len}"
        );
    }
}
