//! Errata: what was checked against the seed texts, and whether it holds (the list is
//! kept by hand; each entry names the test that shows it).

/// One reported erratum, checked against the seed's text.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Erratum {
    /// `"000"` or `"003"`.
    pub seed: &'static str,
    /// Where in the seed.
    pub place: &'static str,
    /// Whether the report holds.
    pub holds: bool,
    /// What the seed prints, what is right, and what Brazo does; the test that shows it.
    pub text: &'static str,
}

/// Every erratum checked, a hand-kept list: `holds` is the reading of the seed's text, and the
/// runs that show it are the tests and checks each entry names (see also the module docs of
/// the robots and laws they concern). Not computed, unlike the findings.
pub const ERRATA: &[Erratum] = &[
    Erratum {
        seed: "000",
        place: "section 2, C(θ, θ') and C θ'",
        holds: true,
        text: "Every entry of the printed Coriolis matrix, and of the printed vector, disagrees with the \
               Christoffel symbols of the printed M; M' - 2C is not skew-symmetric and the free arm's energy \
               drifts. Brazo derives C from M; robot.coriolis = \"printed\" simulates the printed one \
               (tests robots.rs seed000_printed_coriolis_is_wrong, seed_findings.rs).",
    },
    Erratum {
        seed: "000",
        place: "identity before (15), and (15)",
        holds: true,
        text: "The text writes C θ' = -C Δθ' + C θ'_d; since θ' = Δθ' + θ'_d it is +C Δθ' + C θ'_d, and (15) carries \
               the wrong sign (τ + C Δθ' ...). (16) groups -Δθ'^TCΔθ' + ½Δθ'^TM'Δθ' = 0 with the correct sign, so (16) and \
               the laws (19), (21), (23) are unaffected.",
    },
    Erratum {
        seed: "000",
        place: "section 3, exponential stability of (23)",
        holds: true,
        text: "The argument uses dV/dt3 ≤ -(|Δθ|² + |Δθ'|²), but for (22) with (23) dV/dt3 = -Δθ'^TΔθ' exactly: it is 0 \
               wherever Δθ' = 0, whatever Δθ. The -|e|² term is missing, so exponential stability is not shown by \
               this argument (LaSalle still gives asymptotic stability). Test: dV/dt = 0 at Δθ' = 0, Δθ ≠ 0.",
    },
    Erratum {
        seed: "000",
        place: "(20)-(21)",
        holds: true,
        text: "The gradient of the potential of (20) is 2 diag(tanh e) α ln cosh e; (21) prints half of it. The \
               printed law is the gradient law for half the potential, i.e. at α/2 (bit-identical runs): it \
               converges, at half the rate. Both readings are offered (variant = \"printed\" | \"gradient\").",
    },
    Erratum {
        seed: "000",
        place: "(6) and (10)-(23): α",
        holds: true,
        text: "α names both the scalar bound M(θ) ≤ αI of (6) and the gain matrix of (10)-(23) (and section 5.1 \
               then calls the gain's scalar factor α too, 'abusando de la notación'). Brazo's alpha is the gain.",
    },
    Erratum {
        seed: "000",
        place: "Table 4 caption",
        holds: true,
        text: "The caption names controllers 1, 2 and sliding; the table's columns are Ctrl 1, Ctrl 3 and sliding \
               (section 5.3 leaves controller 2 out).",
    },
    Erratum {
        seed: "000",
        place: "Table 3 caption",
        holds: true,
        text: "The caption's threshold 0.05° gives settling times well above the printed ones; 0.05 rad reproduces \
               them (computed in the Table 3 finding).",
    },
    Erratum {
        seed: "000",
        place: "Table 2, reaching columns",
        holds: true,
        text: "For k = 1 and 3 the t_r1 and t_r2 columns are swapped against t_r = |S(0)|/k and against Table 3's \
               λ = 1 row (the same run); k = 50 is in order and k = 10 ties (computed in the Table 2 finding). \
               The effort column is headed E_r where E_τ is meant.",
    },
    Erratum {
        seed: "000",
        place: "text after Figure 17; Figure 22 caption",
        holds: true,
        text: "The text calls controller 3 'ecuación 19' (it is (23)). Figure 22's caption says (23) although it \
               stands between (19)'s Figures 20-21 and (23)'s Figures 24-25: probably (21).",
    },
    Erratum {
        seed: "003",
        place: "(9)-(10), Figure 1a: f",
        holds: true,
        text: "f(x) = tanh(ψx)/√(1 + arctan²(ψx)) is not monotone: it peaks at 0.6487 near ψx = 1.735 and falls to \
               1/√(1 + π²/4) = 0.5370; the text describes it as rising to its bound. The bounds -ρ_l ≤ f ≤ κ_ψ hold \
               with κ_ψ = 0.6487. The first row of (9) also drops the square of arctan (Brazo squares it). \
               Test: seed_findings.rs.",
    },
    Erratum {
        seed: "003",
        place: "(11)",
        holds: true,
        text: "The printed ∂f/∂x is garbled; Brazo uses the derived derivative (checked against finite \
               differences in the tests).",
    },
    Erratum {
        seed: "003",
        place: "(16)",
        holds: true,
        text: "The first line bounds f_pi(q_i, q'_i); the argument is q~_i, as in the other lines.",
    },
    Erratum {
        seed: "003",
        place: "(26)",
        holds: true,
        text: "Substituting q'' of (22) gives -ε0/(1+|q~|) f(q~)^T K_p f(q~) and ρ^TM^-1[K_p f(q~) - ...]; (26) prints K_v in \
               both places. Test: the exact dV/dt at rest equals the K_p form and not the K_v one.",
    },
    Erratum {
        seed: "003",
        place: "(27)-(29), strict Lyapunov function",
        holds: true,
        text: "dV/dt(0) = ρ^Tq'' - ε0/(1+|q~|) f(q~)^TK_p f(q~) > 0 at rest for every Table II case, with or without \
               saturation: the bound (27) treats ρ^TM^-1K_p f(q~), which does not vanish at q' = 0, as if it did \
               (computed in the strict-Lyapunov finding; shown by the dV/dt > 0 shading).",
    },
    Erratum {
        seed: "003",
        place: "section V.A, damping criterion",
        holds: true,
        text: "'Overdamped: γ_i > 1.3 δ_i √τ_i^max' cannot hold with γ_i in (0, 1) unless δ_i √τ_i^max < 0.77; for \
               every Table II case 1.3 δ_i √τ_i^max > 5, so by the criterion every case, τ_so included, is \
               underdamped. Test: seed_findings.rs.",
    },
    Erratum {
        seed: "003",
        place: "rule (30), δ interval",
        holds: true,
        text: "δ_i in (0, ω_i), ω_i = √τ_i^max/2 = (1.94, 3.54, 1.12): most of Table II's δ lie outside it. Brazo \
               applies the rule as printed and warns for each violation.",
    },
    Erratum {
        seed: "003",
        place: "Figure 4 caption",
        holds: true,
        text: "The panel letters repeat: (c) is both τ_sub's torque and τ_a's errors, and (j) and (k) are both \
               'τ_c torque' (one of them is τ_b's).",
    },
    Erratum {
        seed: "003",
        place: "the CICESE parameter set (Brazo's own citation)",
        holds: true,
        text: "The cicese2 model's parameters (l1 = 0.45 m, m = 23.902, 3.880 kg, ...) are Reyes & Kelly, \
               Mechatronics 11 (2001) 267-282, not the Pelican arm of Kelly, Santibáñez & Loría's textbook that \
               the code cited before; the citation is corrected.",
    },
];
