//! The amplitude spectrum of a recorded signal (the chattering of `τ` shows as a peak near the
//! sampling frequency's half): the last `2^k` uniformly spaced samples, mean removed, Hann
//! window, FFT (`rustfft`'s radix-4 algorithm), single-sided amplitude `2 |X_k| / Σ w`.

use rustfft::{algorithm::Radix4, num_complex::Complex, Fft, FftDirection};

/// Most samples transformed (the newest of the recording).
pub const MAX_SAMPLES: usize = 4096;

/// `(frequency Hz, amplitude)` for `k = 1 … N/2` of the newest `N` samples of `points`
/// (`[t, value]`, uniformly spaced in `t`); empty when fewer than 16 samples or the spacing is
/// not positive.
pub fn amplitude_spectrum(points: &[[f32; 2]]) -> Vec<[f64; 2]> {
    let mut n = MAX_SAMPLES.min(points.len());
    if n < 16 {
        return Vec::new();
    }
    n = 1 << (usize::BITS - 1 - n.leading_zeros());
    let tail = &points[points.len() - n..];
    let dt = (f64::from(tail[n - 1][0]) - f64::from(tail[0][0])) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Vec::new();
    }
    let mean = tail.iter().map(|p| f64::from(p[1])).sum::<f64>() / n as f64;
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
        .collect();
    let gain: f64 = window.iter().sum();
    let mut buf: Vec<Complex<f64>> = tail
        .iter()
        .zip(&window)
        .map(|(p, w)| Complex::new((f64::from(p[1]) - mean) * w, 0.0))
        .collect();
    // `n` is a power of two: radix 4 directly, not `FftPlanner`, which would link every
    // algorithm it can choose from (mixed radix, Rader, Bluestein, …) into the web build.
    Radix4::new(n, FftDirection::Forward).process(&mut buf);
    (1..=n / 2)
        .map(|k| [k as f64 / (n as f64 * dt), 2.0 * buf[k].norm() / gain])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_shows_its_frequency_and_amplitude() {
        let dt = 1e-3;
        let pts: Vec<[f32; 2]> = (0..5000)
            .map(|i| {
                let t = i as f64 * dt;
                [
                    t as f32,
                    (0.3 + 2.0 * (2.0 * std::f64::consts::PI * 125.0 * t).sin()) as f32,
                ]
            })
            .collect();
        let s = amplitude_spectrum(&pts);
        assert_eq!(s.len(), 2048);
        let peak = s
            .iter()
            .copied()
            .fold([0.0, 0.0], |a, b| if b[1] > a[1] { b } else { a });
        assert!((peak[0] - 125.0).abs() < 0.5, "peak at {} Hz", peak[0]);
        assert!((peak[1] - 2.0).abs() < 0.05, "amplitude {}", peak[1]);
        assert!(amplitude_spectrum(&pts[..10]).is_empty());
    }
}
