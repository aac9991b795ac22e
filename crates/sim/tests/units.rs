//! Unit tests of brazo-sim's leaf modules (the lane maths, `fmath`, links, the noise of
//! `perturb`, PID's clamp, the map's refinement), kept outside the library: a unit-test harness would compile the
//! whole crate a second time at opt-level 3 in every `cargo test`, the largest single cost of
//! the test build. Everything they test is public.
#![allow(clippy::unwrap_used)]

mod fmath {
    use brazo_sim::fmath::*;

    #[test]
    fn sin_cos_is_sin_and_cos() {
        for k in -2000..=2000 {
            let x = f64::from(k) * 0.0137;
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), sin(x).to_bits(), "sin {x}");
            assert_eq!(c.to_bits(), cos(x).to_bits(), "cos {x}");
        }
    }

    #[test]
    fn sinh_cosh_is_sinh_and_cosh() {
        let ln2 = std::f64::consts::LN_2;
        let mut xs = vec![
            0.0,
            -0.0,
            1e-300,
            f64::MIN_POSITIVE,
            f64::from_bits(0x3e50_0000_0000_0000), // 2^-26
            f64::from_bits(0x3e50_0000_0000_0000) * (1.0 - f64::EPSILON),
            ln2,
            ln2 * (1.0 - f64::EPSILON),
            ln2 * (1.0 + f64::EPSILON),
            1.0,
            22.0,
            709.0,
            710.0,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        xs.extend((-3000..=3000).map(|k| f64::from(k) * 0.000_437));
        xs.extend((-400..=400).map(|k| f64::from(k) * 0.0913));
        for x in xs.iter().flat_map(|&x| [x, -x]) {
            let (s, c) = sinh_cosh(x);
            assert_eq!(s.to_bits(), sinh(x).to_bits(), "sinh {x:e}");
            assert_eq!(c.to_bits(), cosh(x).to_bits(), "cosh {x:e}");
        }
    }

    #[test]
    fn powi_is_exact_for_powers_of_ten() {
        for n in 0..=22 {
            let exact: f64 = format!("1e{n}").parse().unwrap();
            assert_eq!(powi(10.0, n), exact, "10^{n}");
            let inverse: f64 = format!("1e-{n}").parse().unwrap();
            assert_eq!(powi(10.0, -n), inverse, "10^-{n}");
        }
        assert_eq!(powi(-1.5, 3), -3.375);
        assert_eq!(powi(2.0, 0), 1.0);
    }

    #[test]
    fn matches_the_platform_to_a_few_ulp() {
        // Not bit-equality (the point of this module is that the platforms differ), only
        // that every wrapper calls the function its name says.
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs().max(1e-300);
        for k in 1..200 {
            let x = f64::from(k) * 0.031 - 3.0;
            let p = x.abs() + 0.1;
            #[allow(clippy::disallowed_methods)] // the platform's functions, for reference
            let pairs = [
                (sin(p), p.sin()),
                (cos(p), p.cos()),
                (sinh(x), x.sinh()),
                (cosh(x), x.cosh()),
                (tanh(x), x.tanh()),
                (exp(x), x.exp()),
                (ln(p), p.ln()),
                (ln_1p(p), p.ln_1p()),
                (log10(p), p.log10()),
                (powf(p, x), p.powf(x)),
                (atan(x), x.atan()),
                (atan2(x, p), x.atan2(p)),
                (acos(x / 3.2), (x / 3.2).acos()),
                (hypot(x, p), x.hypot(p)),
            ];
            for (i, (a, b)) in pairs.into_iter().enumerate() {
                assert!(close(a, b), "function {i} at {x}: {a} vs {b}");
            }
        }
    }
}

mod lanes {
    use brazo_sim::batch::lanes::*;

    /// A xorshift stream of uniform values in [0, 1) from `seed`.
    fn uniform(mut state: u64) -> impl FnMut() -> f64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1_u64 << 53) as f64
        }
    }

    fn check(xs: &[f64]) {
        for chunk in xs.chunks(LANES) {
            let mut v = [0.0; LANES];
            v[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos(F(v));
            for (i, &x) in chunk.iter().enumerate() {
                let (es, ec) = brazo_sim::fmath::sin_cos(x);
                assert_eq!(
                    s.0[i].to_bits(),
                    es.to_bits(),
                    "sin({x:e}) = {:e}, libm {es:e}",
                    s.0[i]
                );
                assert_eq!(
                    c.0[i].to_bits(),
                    ec.to_bits(),
                    "cos({x:e}) = {:e}, libm {ec:e}",
                    c.0[i]
                );
            }
        }
    }

    #[test]
    fn sin_cos_equals_libm_bit_for_bit() {
        // A xorshift stream over every range the reduction distinguishes.
        let mut next = uniform(0x9e37_79b9_7f4a_7c15_u64);
        let mut xs = Vec::new();
        for scale in [
            1e-9, 1e-3, 0.8, 2.4, 4.0, 7.1, 10.0, 100.0, 1e4, 1e6, 1e7, 1e300,
        ] {
            for _ in 0..20_000 {
                xs.push((2.0 * next() - 1.0) * scale);
            }
        }
        // Near multiples of π/2 (where musl cancels and refines), and the case boundaries.
        for k in -64_i32..=64 {
            let m = f64::from(k) * std::f64::consts::FRAC_PI_2;
            let mut x = m;
            for _ in 0..40 {
                xs.push(x);
                x = f64::from_bits(x.to_bits() + 1);
            }
            for d in [1e-7, 1e-6, 1e-5, 3e-5, 1e-4] {
                xs.push(m * (1.0 + d));
                xs.push(m * (1.0 - d));
            }
        }
        for hi in [
            0x3fe9_21fb_u64,
            0x400f_6a7a,
            0x4002_d97c,
            0x401c_463b,
            0x4015_fdbc,
            0x4139_21fb,
            0x3e46_a09e,
        ] {
            for lo in [0_u64, 1, 0xffff_ffff, 0x8000_0000] {
                let b = (hi << 32) | lo;
                xs.push(f64::from_bits(b));
                xs.push(-f64::from_bits(b));
                xs.push(f64::from_bits(b + (1 << 32)));
            }
        }
        xs.extend([
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ]);
        let nan_free: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
        check(&nan_free);
        let mut v = [0.0; LANES];
        v[0] = f64::NAN;
        v[1] = f64::INFINITY;
        let (s, c) = sin_cos(F(v));
        assert!(s.0[0].is_nan() && c.0[0].is_nan() && s.0[1].is_nan() && c.0[1].is_nan());
    }

    #[test]
    fn sin_cos_fast_is_within_two_ulps_of_libm() {
        let mut next = uniform(0x2545_f491_4f6c_dd1d_u64);
        let mut worst = (0.0_f64, 0.0_f64);
        for scale in [1e-9, 1e-3, 0.8, 2.4, 7.1, 100.0, 1e4, 1e6] {
            for _ in 0..(20_000 / LANES) {
                let x = F(core::array::from_fn(|_| (2.0 * next() - 1.0) * scale));
                let (s, c) = sin_cos_fast(x);
                for i in 0..LANES {
                    let (es, ec) = brazo_sim::fmath::sin_cos(x.0[i]);
                    // Error in units of the last place of the larger of the pair (the
                    // absolute error is what the dynamics see).
                    let ulp = f64::EPSILON * es.abs().max(ec.abs()).max(f64::MIN_POSITIVE);
                    worst.0 = worst.0.max((s.0[i] - es).abs() / ulp);
                    worst.1 = worst.1.max((c.0[i] - ec).abs() / ulp);
                }
            }
        }
        eprintln!(
            "sin_cos_fast worst: sin {:.2} ulp, cos {:.2} ulp",
            worst.0, worst.1
        );
        assert!(worst.0 <= 2.0 && worst.1 <= 2.0, "{worst:?}");
    }

    #[test]
    fn rotate_is_within_two_ulps_of_libm() {
        // Angles over several turns, increments over the whole range `rotate` takes (its
        // ends, zero, tiny and subnormal ones included), against libm at the sum.
        let mut next = uniform(0x5851_f42d_4c95_7f2d_u64);
        let edges = [
            SMALL_ANGLE,
            -SMALL_ANGLE,
            0.0,
            -0.0,
            1e-300,
            5e-324,
            1e-9,
            -3e-5,
        ];
        let mut worst = (0.0_f64, 0.0_f64);
        for round in 0..4_000 {
            let a = F(core::array::from_fn(|_| (2.0 * next() - 1.0) * 20.0));
            let d = F(core::array::from_fn(|l| {
                if round < edges.len() {
                    edges[(round + l) % edges.len()]
                } else {
                    (2.0 * next() - 1.0) * SMALL_ANGLE
                }
            }));
            let (s, c) = rotate(sin_cos(a), d);
            for i in 0..LANES {
                // libm at the rounded sum, moved by the sum's rounding error (TwoSum): the
                // exact sum is what `rotate` turns by.
                let (x, y) = (a.0[i], d.0[i]);
                let sum = x + y;
                let back = sum - x;
                let err = (x - (sum - back)) + (y - back);
                let (s0, c0) = brazo_sim::fmath::sin_cos(sum);
                let (es, ec) = (s0 + c0 * err, c0 - s0 * err);
                let ulp = f64::EPSILON * es.abs().max(ec.abs());
                worst.0 = worst.0.max((s.0[i] - es).abs() / ulp);
                worst.1 = worst.1.max((c.0[i] - ec).abs() / ulp);
            }
        }
        eprintln!(
            "rotate worst: sin {:.2} ulp, cos {:.2} ulp",
            worst.0, worst.1
        );
        assert!(worst.0 <= 2.0 && worst.1 <= 2.0, "{worst:?}");
        // At d = 0 it returns the start's values.
        let a = F::splat(1.25);
        assert_eq!(rotate(sin_cos(a), F::zero()), sin_cos(a));
    }

    #[test]
    fn lane_arithmetic_is_ieee() {
        let a = F([1.0, -2.0, 0.5, 3.0, f64::NAN, 0.0, -0.0, 7.0]);
        let b = F::splat(2.0);
        assert_eq!((a * b + b).0[1], -2.0);
        assert_eq!(a.abs().0[6].to_bits(), 0.0_f64.to_bits());
        let c = a.clamp(F::splat(-1.0), F::splat(1.0));
        assert_eq!(c.0[..4], [1.0, -1.0, 0.5, 1.0]);
        assert!(c.0[4].is_nan());
        assert!(a.is_finite().get(0) && !a.is_finite().get(4));
    }
}

mod link {
    use base64::Engine as _;
    use brazo_sim::link::*;
    use brazo_sim::Scenario;

    /// The links' alphabet (`link.rs`'s own, private there).
    const B64: base64::engine::GeneralPurpose = base64::engine::general_purpose::URL_SAFE_NO_PAD;

    fn preset(name: &str) -> Scenario {
        let text = brazo_sim::presets::preset(name).expect("preset");
        Scenario::from_toml_str(text).expect("valid")
    }

    #[test]
    fn every_preset_round_trips_exactly() {
        for (name, text) in brazo_sim::presets::PRESETS {
            let sc = Scenario::from_toml_str(text).expect("valid");
            let link = encode_link("https://x.invalid/brazo/#old", &sc).expect("encodes");
            assert!(link.starts_with("https://x.invalid/brazo/#v1="), "{link}");
            assert!(link.len() < 2000, "{name}: {} chars", link.len());
            let back = decode(&link).expect("decodes");
            assert_eq!(back, sc, "{name}");
            // Floats carry their bits.
            assert_eq!(back.duration_s.to_bits(), sc.duration_s.to_bits());
        }
    }

    #[test]
    fn damaged_links_say_what_is_wrong() {
        let sc = preset("feeding_circle.toml");
        let frag = encode_fragment(&sc).expect("encodes");
        assert!(matches!(decode("https://x/"), Err(LinkError::Missing)));
        assert!(matches!(decode("#hello"), Err(LinkError::Missing)));
        assert!(matches!(
            decode(&frag.replacen("v1=", "v2=", 1)),
            Err(LinkError::UnknownVersion(v)) if v == "2"
        ));
        assert!(matches!(decode("#v1=@@@"), Err(LinkError::Base64(_))));
        let cut = &frag[..frag.len() / 2];
        assert!(matches!(decode(cut), Err(LinkError::Inflate(_))), "{cut}");
        let not_toml = format!(
            "v1={}",
            B64.encode(miniz_oxide::deflate::compress_to_vec(b"duration_s = -1", 9))
        );
        let e = decode(&not_toml).expect_err("invalid scenario");
        assert!(e.to_string().contains("invalid"), "{e}");
        let bomb = vec![b' '; MAX_SCENARIO_BYTES + 10];
        let bomb = format!(
            "v1={}",
            B64.encode(miniz_oxide::deflate::compress_to_vec(&bomb, 9))
        );
        assert!(matches!(decode(&bomb), Err(LinkError::Inflate(_))));
    }
}

mod perturb {
    use brazo_sim::perturb::*;

    #[test]
    fn gaussian_is_standard_normal_and_reproducible() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n).map(|k| gaussian(7, STREAM_Q, k, 0)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert_eq!(gaussian(7, STREAM_Q, 12345, 0), xs[12345]);
        assert_ne!(gaussian(8, STREAM_Q, 12345, 0), xs[12345]);
        assert_ne!(gaussian(7, STREAM_Q, 12345, 1), xs[12345]);
        // Neighbouring values are uncorrelated.
        let lag1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n as f64;
        assert!(lag1.abs() < 0.01, "lag-1 correlation {lag1}");
    }

    #[test]
    fn payload_moves_the_centre_of_mass_to_the_tip() {
        let (m, lc, i) = link_with_payload(1.0, 0.5, 0.1, 1.0, 1.0);
        assert_eq!(m, 2.0);
        assert!((lc - 0.75).abs() < 1e-15);
        // 0.1 + 1·0.25² + 1·0.25²
        assert!((i - 0.225).abs() < 1e-15);
        assert_eq!(link_with_payload(1.0, 0.5, 0.1, 1.0, 0.0), (1.0, 0.5, 0.1));
    }
}

mod pid_gravity {
    use brazo_sim::control::{ControlInput, PidGravity};
    use brazo_sim::linalg::{Matrix, Vector};
    use brazo_sim::reference::ReferenceSample;
    use brazo_sim::robot::Dynamics;

    /// The law at `q̃ = qt`, at rest, with integral `z` (gravity 0.5 N m on each joint).
    fn at(law: &PidGravity<2>, qt: [f64; 2], z: [f64; 2]) -> (Vector<2>, Vector<2>) {
        let mut reference = ReferenceSample::<2>::zeros();
        reference.q = Vector::<2>::new(qt[0], qt[1]);
        let (q, dq, z) = (
            Vector::<2>::zeros(),
            Vector::<2>::zeros(),
            Vector::<2>::new(z[0], z[1]),
        );
        let dynamics = Dynamics::new(
            Matrix::<2>::identity(),
            Matrix::<2>::zeros(),
            Vector::<2>::new(0.5, 0.5),
            &dq,
        );
        let x = ControlInput {
            t_s: 0.0,
            q: &q,
            dq: &dq,
            z: &z,
            reference: &reference,
            dynamics: &dynamics,
            friction: None,
            mdot: None,
        };
        (x.torque(law), x.state_rate(law))
    }

    #[test]
    fn the_integral_term_is_clamped_and_stops_winding_up_outward_only() {
        let law = PidGravity {
            kp: Vector::<2>::new(10.0, 10.0),
            ki: Vector::<2>::new(2.0, 2.0),
            kv: Vector::<2>::new(1.0, 1.0),
            i_max: Vector::<2>::new(0.3, 0.3),
        };
        // Inside the bound: τ = kp q̃ + ki z + g, ż = q̃.
        let (tau, rate) = at(&law, [0.1, -0.1], [0.05, -0.05]);
        assert!((tau[0] - (1.0 + 0.1 + 0.5)).abs() < 1e-15, "{tau}");
        assert_eq!(rate, Vector::<2>::new(0.1, -0.1));
        // Wound past the bound: the term is ±i_max, and the error pushing outward is not
        // integrated; pushing inward is.
        let (tau, rate) = at(&law, [0.1, 0.1], [10.0, -10.0]);
        assert!((tau[0] - (1.0 + 0.3 + 0.5)).abs() < 1e-15, "{tau}");
        assert!((tau[1] - (1.0 - 0.3 + 0.5)).abs() < 1e-15, "{tau}");
        assert_eq!(rate, Vector::<2>::new(0.0, 0.1));
    }
}

mod map {
    use brazo_sim::map::*;
    use brazo_sim::sweep::SweepCell;

    fn cell(a: f64, b: f64, class: Class, t: f64) -> SweepCell {
        SweepCell {
            q1_0_deg: a,
            q2_0_deg: b,
            settled: class == Class::Settled,
            settling_s: (class == Class::Settled).then_some(t),
            diverged: class == Class::Diverged,
        }
    }

    /// The map the browser check computes (the default preset, 17 × 17, exact, 3 s a start):
    /// the scalar engine's cells and the batch engine's have the committed digest, which the
    /// browser's map (the batch engine in Web Workers, simd128 lanes) must equal bit for bit.
    #[test]
    fn the_browser_checks_map_has_the_committed_digest() {
        let golden = include_str!("../../../tests/golden/map_digest.txt");
        let line = golden
            .lines()
            .find(|l| l.starts_with("feeding_circle "))
            .expect("a line for feeding_circle");
        let want = line.split_whitespace().last().expect("a digest");
        let mut sc = brazo_sim::Scenario::from_toml_str(
            brazo_sim::presets::preset("feeding_circle").expect("the default preset"),
        )
        .expect("it parses");
        sc.duration_s = 3.0;
        let n = points_per_axis(4);
        let points: Vec<(f64, f64)> = (0..n * n)
            .map(|k| (angle_deg(k / n, n), angle_deg(k % n, n)))
            .collect();
        let scalar: Vec<Option<SweepCell>> = points
            .iter()
            .map(|&(a, b)| Some(brazo_sim::sweep::run_point(&sc, a, b)))
            .collect();
        let batch = brazo_sim::sweep::batch_for(&sc).expect("the batch engine runs it");
        let lanes: Vec<Option<SweepCell>> = brazo_sim::sweep::run_points(&batch, &sc, &points)
            .into_iter()
            .map(Some)
            .collect();
        let digest = brazo_sim::sweep::cells_digest(&scalar);
        assert_eq!(digest, brazo_sim::sweep::cells_digest(&lanes));
        assert_eq!(
            digest, want,
            "tests/golden/map_digest.txt is stale: {digest}"
        );
        // A cell changed by one bit changes the digest.
        let mut moved = scalar.clone();
        if let Some(Some(c)) = moved.get_mut(7) {
            c.q2_0_deg = f64::from_bits(c.q2_0_deg.to_bits() ^ 1);
        }
        assert_ne!(brazo_sim::sweep::cells_digest(&moved), digest);
    }

    #[test]
    fn the_levels_cover_the_finest_grid_once() {
        for finest in LEVELS {
            let n = points_per_axis(finest);
            let mut seen = vec![0; n * n];
            for k in FIRST_LEVEL..=finest {
                for (i, j) in new_points(k, finest) {
                    seen[i * n + j] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "level {finest}");
            assert_eq!(angle_deg(0, n), -180.0);
            assert_eq!(angle_deg(n - 1, n), 180.0);
            assert_eq!(angle_deg(n / 2, n), 0.0);
        }
    }

    /// A disc basin (settling time growing with the radius, diverging outside): the basin rule
    /// runs the points near the rim and where the time varies fast, interpolates the rest, and
    /// its map has the exact map's class on every cell but a thin band at the rim.
    #[test]
    fn the_basin_rule_runs_the_rim_and_interpolates_the_rest() {
        let truth = |a: f64, b: f64| {
            let r = (a * a + b * b).sqrt();
            if r < 120.0 {
                cell(a, b, Class::Settled, 1.0 + r / 60.0)
            } else {
                cell(a, b, Class::Diverged, 0.0)
            }
        };
        let run = |pts: &[(f64, f64)]| pts.iter().map(|&(a, b)| truth(a, b)).collect();
        let exact = refine_map(6, Refinement::Exact, run);
        assert_eq!(exact.computed(), 65 * 65);
        let basin = refine_map(6, Refinement::Basin { tolerance_s: 0.2 }, run);
        let computed = basin.computed();
        assert!(
            computed < 65 * 65 / 2,
            "the basin rule ran {computed} of 4225 points"
        );
        // The coarse levels are run whole.
        assert!(computed >= 17 * 17);
        let differ = exact.classes_differing(&basin);
        assert!(differ <= 42, "{differ} cells of another class");
        for (k, (e, b)) in exact.cells.iter().zip(&basin.cells).enumerate() {
            if !basin.interpolated[k] {
                assert_eq!(e, b, "a computed cell is the exact map's");
            } else if let (Some(te), Some(tb)) = (e.settling_s, b.settling_s) {
                assert!((te - tb).abs() <= 0.2, "cell {k}: {te} vs {tb}");
            }
        }
    }

    #[test]
    fn a_tolerance_of_zero_runs_every_point_whose_neighbours_differ_at_all() {
        let run = |pts: &[(f64, f64)]| {
            pts.iter()
                .map(|&(a, b)| cell(a, b, Class::Settled, 1.0 + a.abs()))
                .collect()
        };
        let basin = refine_map(5, Refinement::Basin { tolerance_s: 0.0 }, run);
        // Along q2 the time is constant: the points between two of one column are interpolated.
        assert!(basin.computed() < 33 * 33);
        let uniform = refine_map(5, Refinement::Basin { tolerance_s: 0.0 }, |pts| {
            pts.iter()
                .map(|&(a, b)| cell(a, b, Class::NotSettled, 0.0))
                .collect()
        });
        assert_eq!(
            uniform.computed(),
            17 * 17,
            "a uniform map runs its coarse levels only"
        );
    }
}

mod wgsl {
    use brazo_sim::real::{Fun, Real};
    use brazo_sim::wgsl::{Sym, Trace, TIME_INPUT};

    fn name(k: u32) -> String {
        if k == TIME_INPUT {
            "t".into()
        } else {
            format!("x[{k}]")
        }
    }

    /// A traced expression: constants folded in f64, equal nodes shared, only what the
    /// outputs read written, WGSL's argument order for select.
    #[test]
    fn a_trace_folds_constants_shares_nodes_and_writes_wgsl() {
        let trace = Trace::open().unwrap();
        assert!(Trace::open().is_err(), "two traces open on one thread");
        let x = Sym::input(0);
        let k = Sym::splat(3.0) * Sym::splat(4.0); // folded: 12
        let y = x * k + x * k; // `x * k` once
        let s = Real::select(x.gt(Sym::zero()), y, -y);
        let _unused = x.fun(Fun::Cosh);
        let t = Sym::splat(Sym::TIME) * Sym::splat(2.0);
        let out = trace
            .finish(
                &[("a".into(), s), ("b".into(), t.fun(Fun::Sin))],
                &[],
                &name,
                "",
            )
            .unwrap();
        assert!(out.contains("x[0] * 1.2e1f"), "{out}");
        assert_eq!(out.matches("* 1.2e1f").count(), 1, "{out}");
        assert!(out.contains("select("), "{out}");
        assert!(out.contains("t * 2e0f"), "{out}");
        assert!(!out.contains("cosh"), "an unread node was written: {out}");
        assert!(out.lines().last().unwrap().starts_with("b = v"), "{out}");
    }

    /// A law that calls a function without naming it has no GPU form, and says so.
    #[test]
    fn an_unnamed_function_has_no_gpu_form() {
        let trace = Trace::open().unwrap();
        let y = Sym::input(0).map(|v| v * v);
        let err = trace
            .finish(&[("a".into(), y)], &[], &name, "")
            .unwrap_err();
        assert!(err.contains("Real::map"), "{err}");
        // The trace closed: another opens.
        drop(Trace::open().unwrap());
    }
}
