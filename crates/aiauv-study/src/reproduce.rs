//! The paper's three simulations (Sec. IV-B) and every claim of Sec. IV-B/IV-C held against what
//! we measure.

use aiauv_sim::{RunError, RunOutput, Scenario, run};
use serde::Serialize;

/// One claim of the paper, with our measurement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim {
    /// Short identifier.
    pub id: String,
    /// What the paper says.
    pub claim: String,
    /// Where it says it.
    pub source: String,
    /// What we measured, in words and numbers.
    pub measured: String,
    /// Whether our result agrees with the claim.
    pub holds: bool,
    /// Reading or explanation, where needed.
    pub note: String,
}

/// The runs and the claims.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// Case 1 on the double integrator (Sec. II form).
    pub case1: RunOutput,
    /// Case 1 on the AIAUV.
    pub case1_plant: RunOutput,
    /// Case 2 on the AIAUV.
    pub case2: RunOutput,
    /// Case 3 on the AIAUV.
    pub case3: RunOutput,
    /// Every claim.
    pub claims: Vec<Claim>,
}

fn max_diff(r: &RunOutput, a: &str, b: &str) -> f64 {
    let (x, y) = (
        r.trajectory.column(a).unwrap_or_default(),
        r.trajectory.column(b).unwrap_or_default(),
    );
    x.iter()
        .zip(&y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

fn fmt_opt(t: Option<f64>) -> String {
    t.map_or("never".into(), |v| format!("{v:.2} s"))
}

/// The claims collected, with one way to add one.
struct Claims(Vec<Claim>);

impl Claims {
    fn add(
        &mut self,
        id: &str,
        claim: &str,
        source: &str,
        measured: String,
        holds: bool,
        note: &str,
    ) {
        self.0.push(Claim {
            id: id.into(),
            claim: claim.into(),
            source: source.into(),
            measured,
            holds,
            note: note.into(),
        })
    }
}

/// The paper's three cases on the AIAUV, by number.
type Cases<'a> = [(&'a str, &'a RunOutput); 3];

/// Convergence, no collision, limits: per case.
fn per_case(c: &mut Claims, cases: Cases<'_>) {
    for (k, r) in cases {
        let s = &r.summary;
        c.add(
            &format!("case{k}-converges"),
            &format!("Case {k}: the joint errors converge to zero."),
            "Sec. IV-C; Figs. 2a, 3a, 4a",
            format!(
                "‖q̃(30 s)‖ = {:.2e} rad; stays below 1e-2 rad after {}, below 1e-3 rad after {}",
                s.final_error_norm,
                fmt_opt(s.settle_time_1e_2),
                fmt_opt(s.settle_time_1e_3)
            ),
            r.failure.is_none() && s.final_error_norm < 1e-3,
            "",
        );
        c.add(
            &format!("case{k}-no-collision"),
            &format!("Case {k}: no collision between links."),
            "Sec. IV-C",
            format!(
                "smallest link-sphere clearance {:.4} m (links {}, t = {:.2} s)",
                s.min_clearance, s.min_clearance_pair, s.min_clearance_time
            ),
            r.failure.is_none() && s.min_clearance > 0.0,
            "",
        );
        c.add(
            &format!("case{k}-joint-limits"),
            &format!("Case {k}: the joint limits ±π/2 are respected."),
            "Sec. III-C, IV-B",
            format!(
                "largest |q_i| = {:.4} rad (joint {})",
                s.max_abs_q, s.max_abs_q_joint
            ),
            s.physical_limits_respected,
            "Joints 3 and 5 start and end at exactly π/2 (q(0) and q_d of the paper).",
        );
    }
}

/// Case 1's joint groups move alike.
fn symmetry(c: &mut Claims, case1_plant: &RunOutput) {
    let sym = ["q1 q7", "q3 q5", "q2 q4", "q2 q6", "q2 q8"]
        .iter()
        .map(|p| {
            let (a, b) = p.split_once(' ').unwrap();
            max_diff(case1_plant, a, b)
        })
        .fold(0.0, f64::max);
    c.add(
        "case1-symmetry",
        "Case 1: joints 1 and 7, 3 and 5, and 2, 4, 6 and 8 behave alike (their curves coincide).",
        "Sec. IV-B; Fig. 2",
        format!("largest difference within those groups: {sym:.2e} rad"),
        sym < 1e-2,
        "They coincide to the eye, not exactly: ∂g^c/∂ξ_j differs per joint, so ξ̇ does. With β^c = 0 \
         they are identical to the last bit.",
    );
}

/// The inequalities (10) per case, in both forms.
fn certificates(c: &mut Claims, cases: Cases<'_>) {
    for (k, r) in cases {
        let s = &r.summary;
        let text = match k {
            "1" => "Case 1: both inequalities (10) hold throughout.",
            "2" => "Case 2: the inequalities (10) do not hold throughout.",
            _ => "Case 3: only HJI1 fails; HJI2 holds.",
        };
        let derived = format!(
            "derived form: min HJI1 = {:.2e}, max HJI2 = {:.2e}",
            s.hji1_min, s.hji2_max
        );
        let printed = format!(
            "printed form: min HJI1 = {:.2e}, max HJI2 = {:.2e}",
            s.hji1_printed_min, s.hji2_printed_max
        );
        let matches = |h1: f64, h2: f64, held: bool| match k {
            "1" => held,
            "2" => !held,
            _ => h1 < 0.0 && h2 <= 0.0,
        };
        let holds_derived = matches(s.hji1_min, s.hji2_max, s.hji_held);
        let holds_printed = matches(s.hji1_printed_min, s.hji2_printed_max, s.hji_printed_held);
        c.add(
            &format!("case{k}-hji-derived"),
            text,
            "Sec. IV-B",
            derived,
            holds_derived,
            "Derived form of (10) (consistent with (16) and the substitution of (12)).",
        );
        c.add(
            &format!("case{k}-hji-printed"),
            text,
            "Sec. IV-B",
            printed,
            holds_printed,
            "Form of (10) as printed (cross terms ½, ∂V1/∂ξ ξ̇ as last term of (10a)).",
        );
    }
}

/// Case 3 against case 2: speed, attenuation, effort.
fn case3_against_case2(c: &mut Claims, case2: &RunOutput, case3: &RunOutput) {
    let (s2, s3) = (&case2.summary, &case3.summary);
    let faster = matches!((s3.settle_time_1e_2, s2.settle_time_1e_2), (Some(a), Some(b)) if a < b)
        && matches!((s3.settle_time_1e_3, s2.settle_time_1e_3), (Some(a), Some(b)) if a < b);
    c.add(
        "case3-faster",
        "Case 3 (Q1 = 10 I) converges faster than case 2.",
        "Sec. IV-C; Figs. 3a, 4a",
        format!(
            "settling below 1e-2 rad: {} vs {}; below 1e-3 rad: {} vs {} (case 3 vs case 2)",
            fmt_opt(s3.settle_time_1e_2),
            fmt_opt(s2.settle_time_1e_2),
            fmt_opt(s3.settle_time_1e_3),
            fmt_opt(s2.settle_time_1e_3)
        ),
        faster,
        "",
    );
    c.add(
        "case3-attenuation",
        "Case 3 attenuates the disturbance better than case 2.",
        "Sec. IV-C; Figs. 3a, 4a",
        format!(
            "√(∫‖x‖²/∫‖w‖²) = {:.3} vs {:.3}; ∫‖x‖² = {:.3} vs {:.3} against ∫‖w‖² = {:.2} vs {:.2} (case 3 vs case 2)",
            s3.state_gain_estimate,
            s2.state_gain_estimate,
            s3.x_energy,
            s2.x_energy,
            s3.w_energy,
            s2.w_energy
        ),
        s3.state_gain_estimate < s2.state_gain_estimate,
        "w = q̈ - u*, the model mismatch of (42) that the double integrator sees. The gain to z1 is not \
         comparable between the cases (z1 contains Q1); the gain to the state x is.",
    );
    c.add(
        "case3-effort",
        "Case 3 pays for it with more control effort than case 2.",
        "Sec. IV-C; Figs. 3b, 4b",
        format!(
            "∫‖u‖² dt = {:.2} vs {:.2}; largest |τ| = {:.1} vs {:.1} N·m (case 3 vs case 2)",
            s3.control_effort,
            s2.control_effort,
            s3.max_abs_tau.unwrap_or(f64::NAN),
            s2.max_abs_tau.unwrap_or(f64::NAN)
        ),
        s3.control_effort > s2.control_effort,
        "",
    );
}

/// Case 1 on the plant against the double integrator, and the ξ(0) search.
fn case1_and_search(c: &mut Claims, case1: &RunOutput, case1_plant: &RunOutput) {
    let d = (1..=8)
        .map(|i| {
            let n = format!("q{i}");
            let (a, b) = (
                case1.trajectory.column(&n).unwrap_or_default(),
                case1_plant.trajectory.column(&n).unwrap_or_default(),
            );
            a.iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    c.add(
        "case1-exact-linearisation",
        "With exact estimates the feedback linearisation (41) yields the double integrator (45).",
        "Sec. III-B",
        format!(
            "joint trajectories of case 1 on the AIAUV and on the double integrator differ by at most {d:.2e} rad"
        ),
        d < 1e-6,
        "",
    );
    let dist = case1.summary.xi_search_distance;
    c.add(
        "xi0-search-distance",
        "The search for ξ(0) from ξ_0 ends at ‖ξ(0) − ξ_0‖ = 0.07.",
        "Sec. IV-B",
        format!("‖ξ(0) − ξ_0‖ = {dist:.3}: ξ_0 already satisfies every constraint"),
        (dist - 0.07).abs() < 0.005,
        "With the spec's readings (R2 = [[1.2, −1], [−1, 1.2]] ⊗ I, the two OCR-lost entries of ξ_0 restored \
         from the 3–5 symmetry), ξ_0 is admissible, joints 3 and 5 exactly at their lower limit; no reading \
         found explains 0.07.",
    );
}

/// What the barrier weights buy: the same runs with β^l = β^c = 0 (and the same ξ(0)).
fn barriers(c: &mut Claims, case1_plant: &RunOutput, case2: &RunOutput) -> Result<(), RunError> {
    // What the barrier weights buy: the same runs with β^l = β^c = 0 (and the same ξ(0)).
    let base1 = run(&Scenario::paper_case1_plant().baseline())?;
    let base2 = run(&Scenario::paper_case2().baseline())?;
    let kept = |r: &RunOutput| {
        r.failure.is_none() && r.summary.min_clearance > 0.0 && r.summary.physical_limits_respected
    };
    c.add(
        "barriers-avoid",
        "The barrier weights (46)–(50) are what keeps the links apart and within their limits (\"boundedness of h2ᵀh2 … is what ensures collision avoidance\").",
        "Sec. III-C, Sec. V",
        format!(
            "without them (β^l = β^c = 0, same ξ(0)): case 1 clearance {:.4} m (with: {:.4} m), largest |q| {:.4} rad; \
             case 2 clearance {:.4} m (with: {:.4} m), largest |q| {:.4} rad; collision-free and within limits: {}",
            base1.summary.min_clearance,
            case1_plant.summary.min_clearance,
            base1.summary.max_abs_q,
            base2.summary.min_clearance,
            case2.summary.min_clearance,
            base2.summary.max_abs_q,
            kept(&base1) && kept(&base2)
        ),
        !(kept(&base1) && kept(&base2)),
        "The runs stay clear because of ξ(0) (ξ_0's ξ_q̇ = −10 drives the transient), not because of the weights: \
         u* sees them only through P̄(ξ), which grows near a pole and stiffens the pull toward q_d without pushing \
         any link away. Started from ξ(0) = x(0), links 1 and 9 collide at 0.17–0.26 s for every β^c from 0.01 \
         to 10, the earlier the larger β^c.",
    );
    Ok(())
}

/// Runs the three cases and evaluates the claims.
///
/// # Errors
/// [`RunError`] if a built-in scenario fails to run (it should not).
pub fn reproduce() -> Result<Reproduction, RunError> {
    let case1 = run(&Scenario::paper_case1())?;
    let case1_plant = run(&Scenario::paper_case1_plant())?;
    let case2 = run(&Scenario::paper_case2())?;
    let case3 = run(&Scenario::paper_case3())?;
    let mut c = Claims(Vec::new());
    let cases = [("1", &case1_plant), ("2", &case2), ("3", &case3)];
    per_case(&mut c, cases);
    symmetry(&mut c, &case1_plant);
    certificates(&mut c, cases);
    case3_against_case2(&mut c, &case2, &case3);
    case1_and_search(&mut c, &case1, &case1_plant);
    barriers(&mut c, &case1_plant, &case2)?;
    Ok(Reproduction {
        case1,
        case1_plant,
        case2,
        case3,
        claims: c.0,
    })
}

/// The claims as a Markdown table.
pub fn claims_markdown(claims: &[Claim]) -> String {
    let mut s = String::from(
        "# The paper's claims against our results\n\n\
         Paper: *Collision Avoidance using Mixed H2/H∞ Control for an Articulated Intervention-AUV*, Sec. IV.\n\
         Produced by `aiauv reproduce`. The inequalities (10) are evaluated in two forms: derived (consistent \
         with (16)) and as printed.\n\n\
         | id | claim | source | measured | holds | note |\n|---|---|---|---|---|---|\n",
    );
    // A `|` inside a cell (|q_i|, ‖…‖ written with bars) would end the cell.
    let cell = |x: &str| x.replace('|', "\\|");
    for c in claims {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            c.id,
            cell(&c.claim),
            c.source,
            cell(&c.measured),
            if c.holds { "yes" } else { "**no**" },
            cell(&c.note)
        ));
    }
    let held = claims.iter().filter(|c| c.holds).count();
    s.push_str(&format!("\n{held} of {} claims hold.\n", claims.len()));
    s
}
