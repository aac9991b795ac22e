//! The amplitude spectrum of a recorded signal (the chattering of `τ` shows as a peak near the
//! sampling frequency's half): the last `2^k` uniformly spaced samples, mean removed, Hann
//! window, FFT (`rustfft`'s radix-4 algorithm), single-sided amplitude `2 |X_k| / Σ w`.
//!
//! [`SpectrumCache`] keeps each curve's spectrum with the state of the curve it came from, so a
//! paused run's spectra are not computed again every frame, and the transform's plan and window
//! are made once per length, not once per curve and frame.

use std::collections::HashMap;

use rustfft::{algorithm::Radix4, num_complex::Complex, Fft, FftDirection};

use crate::series::Series;

/// Most samples transformed (the newest of the recording).
pub const MAX_SAMPLES: usize = 4096;

/// The transform of one length: its plan, Hann window and the window's sum.
struct Plan {
    fft: Radix4<f64>,
    window: Vec<f64>,
    gain: f64,
}

impl Plan {
    fn new(n: usize) -> Self {
        let window: Vec<f64> = (0..n)
            .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
            .collect();
        Self {
            // `n` is a power of two: radix 4 directly, not `FftPlanner`, which would link every
            // algorithm it can choose from (mixed radix, Rader, Bluestein, …) into the web build.
            fft: Radix4::new(n, FftDirection::Forward),
            gain: window.iter().sum(),
            window,
        }
    }

    fn spectrum(&self, points: &[[f32; 2]]) -> Vec<[f64; 2]> {
        let n = self.window.len();
        let Some(tail) = transformed(points).filter(|t| t.len() == n) else {
            return Vec::new();
        };
        let dt = (f64::from(tail[n - 1][0]) - f64::from(tail[0][0])) / (n - 1) as f64;
        if !(dt.is_finite() && dt > 0.0) {
            return Vec::new();
        }
        let mean = tail.iter().map(|p| f64::from(p[1])).sum::<f64>() / n as f64;
        let mut buf: Vec<Complex<f64>> = tail
            .iter()
            .zip(&self.window)
            .map(|(p, w)| Complex::new((f64::from(p[1]) - mean) * w, 0.0))
            .collect();
        self.fft.process(&mut buf);
        (1..=n / 2)
            .map(|k| [k as f64 / (n as f64 * dt), 2.0 * buf[k].norm() / self.gain])
            .collect()
    }
}

/// The newest `2^k` points (at most [`MAX_SAMPLES`]), or `None` under 16.
fn transformed(points: &[[f32; 2]]) -> Option<&[[f32; 2]]> {
    let n = MAX_SAMPLES.min(points.len());
    if n < 16 {
        return None;
    }
    let n = 1 << (usize::BITS - 1 - n.leading_zeros());
    Some(&points[points.len() - n..])
}

/// `(frequency Hz, amplitude)` for `k = 1 … N/2` of the newest `N` samples of `points`
/// (`[t, value]`, uniformly spaced in `t`); empty when fewer than 16 samples or the spacing is
/// not positive.
pub fn amplitude_spectrum(points: &[[f32; 2]]) -> Vec<[f64; 2]> {
    match transformed(points) {
        Some(tail) => Plan::new(tail.len()).spectrum(tail),
        None => Vec::new(),
    }
}

/// What a cached spectrum was computed from: the curve's store generation (a reset), its
/// compactions, its length and its newest point. The spectrum reads only the newest points, and
/// a curve only ever grows at its end or is compacted, so equal stamps mean equal input.
type Stamp = (u64, u64, usize, Option<[u32; 2]>);

/// A curve's identity for [`SpectrumCache`]: its store's id and its joint.
pub type CurveKey = (u64, usize);

/// Spectra of the curves drawn last frame, keyed by [`CurveKey`], and the plans of the
/// lengths used.
#[derive(Default)]
pub struct SpectrumCache {
    spectra: HashMap<CurveKey, (Stamp, Vec<[f64; 2]>)>,
    plans: HashMap<usize, Plan>,
    /// Transforms computed since the cache was made (what the tests count).
    pub computed: u64,
}

impl SpectrumCache {
    /// The spectrum of `series` (see [`amplitude_spectrum`]), computed again only when the
    /// curve changed since the last call with the same `key` and `generation`.
    pub fn spectrum(&mut self, key: CurveKey, generation: u64, series: &Series) -> &[[f64; 2]] {
        let last = series
            .points
            .last()
            .map(|p| [p[0].to_bits(), p[1].to_bits()]);
        let stamp = (generation, series.compactions, series.points.len(), last);
        let fresh = self.spectra.get(&key).is_some_and(|(s, _)| *s == stamp);
        if !fresh {
            let spectrum = match transformed(&series.points) {
                Some(tail) => {
                    self.computed += 1;
                    self.plans
                        .entry(tail.len())
                        .or_insert_with(|| Plan::new(tail.len()))
                        .spectrum(tail)
                }
                None => Vec::new(),
            };
            self.spectra.insert(key, (stamp, spectrum));
        }
        &self.spectra[&key].1
    }

    /// Forgets the spectra of curves not in `keep` (runs removed, a smaller arm).
    pub fn retain(&mut self, keep: &[CurveKey]) {
        self.spectra.retain(|k, _| keep.contains(k));
    }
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

    /// The cache gives what `amplitude_spectrum` gives, and computes a curve's spectrum again
    /// only when the curve changed (a new point, a reset), not every call.
    #[test]
    fn the_cache_recomputes_only_a_changed_curve() {
        use crate::series::{SeriesKey, SeriesStore};
        let mut store = SeriesStore::default();
        for i in 0..3000 {
            let t = i as f32 * 1e-3;
            store.push(SeriesKey::Tau(0), [t, (t * 400.0).sin()]);
        }
        let mut cache = SpectrumCache::default();
        let key = (7, 0);
        let direct = amplitude_spectrum(&store.series[&SeriesKey::Tau(0)].points);
        assert_eq!(direct.len(), 1024);
        for _ in 0..3 {
            let s = cache.spectrum(key, store.generation, &store.series[&SeriesKey::Tau(0)]);
            assert_eq!(s, &direct[..]);
        }
        assert_eq!(
            cache.computed, 1,
            "an unchanged curve is not transformed again"
        );
        store.push(SeriesKey::Tau(0), [3.0, 0.5]);
        let moved = cache
            .spectrum(key, store.generation, &store.series[&SeriesKey::Tau(0)])
            .to_vec();
        assert_eq!(cache.computed, 2);
        assert_eq!(
            moved,
            amplitude_spectrum(&store.series[&SeriesKey::Tau(0)].points)
        );
        assert_ne!(moved, direct);
        // A reset that records the same points again is still a new curve (its generation).
        let points = store.series[&SeriesKey::Tau(0)].points.clone();
        store.clear();
        for p in points {
            store.push(SeriesKey::Tau(0), p);
        }
        let again = cache.spectrum(key, store.generation, &store.series[&SeriesKey::Tau(0)]);
        assert_eq!(again, &moved[..]);
        assert_eq!(cache.computed, 3);
        assert!(cache.spectrum((8, 0), 0, &Default::default()).is_empty());
        assert_eq!(
            cache.computed, 3,
            "fewer than 16 points: nothing to transform"
        );
        cache.retain(&[]);
        assert!(cache.spectra.is_empty());
    }
}
