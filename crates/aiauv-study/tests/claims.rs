//! Every claim of the paper's Sec. IV-B/IV-C, pinned to what we measure (CONTROLLER.md §1, §4:
//! the derived form of (10) and the printed form are both evaluated).

use aiauv_study::reproduce;

#[test]
fn every_claim_is_pinned() {
    let r = reproduce().unwrap();
    let get = |id: &str| {
        r.claims
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no claim {id}"))
    };
    // Convergence, no collision, joint limits: all three cases (as the paper reports).
    for k in 1..=3 {
        for what in ["converges", "no-collision", "joint-limits"] {
            let c = get(&format!("case{k}-{what}"));
            assert!(c.holds, "{}: {}", c.id, c.measured);
        }
    }
    assert!(get("case1-symmetry").holds);
    assert!(get("case1-exact-linearisation").holds);
    // Case 1: both forms of (10) hold throughout, as the paper reports.
    assert!(get("case1-hji-derived").holds && get("case1-hji-printed").holds);
    // Cases 2 and 3: the printed form reproduces the paper's pattern (fails in case 2; only HJI1
    // fails in case 3); the derived form holds throughout, so the paper's statement does not hold
    // for it — the finding CONTROLLER.md §1 anticipates.
    assert!(get("case2-hji-printed").holds && get("case3-hji-printed").holds);
    assert!(!get("case2-hji-derived").holds && !get("case3-hji-derived").holds);
    let (s2, s3) = (&r.case2.summary, &r.case3.summary);
    assert!(s2.hji_held && s3.hji_held);
    assert!(s2.hji1_printed_min < 0.0 && s2.hji2_printed_max < 0.0);
    assert!(s3.hji1_printed_min < 0.0 && s3.hji2_printed_max < 0.0);
    // Case 3 against case 2: faster, better attenuation, more effort.
    for id in ["case3-faster", "case3-attenuation", "case3-effort"] {
        let c = get(id);
        assert!(c.holds, "{}: {}", c.id, c.measured);
    }
    assert!(s3.settle_time_1e_2.unwrap() < s2.settle_time_1e_2.unwrap() - 1.0);
    assert!(s3.control_effort > 1.3 * s2.control_effort);
    // The one figure we do not reproduce: the paper's ‖ξ(0) − ξ_0‖ = 0.07 (ours: 0, ξ_0 admissible).
    let c = get("xi0-search-distance");
    assert!(!c.holds && r.case1.summary.xi_search_distance == 0.0);
    assert_eq!(r.claims.len(), 22);
    assert_eq!(r.claims.iter().filter(|c| c.holds).count(), 18);
    let md = aiauv_study::claims_markdown(&r.claims);
    assert!(md.contains("| case3-effort |") && md.contains("18 of 22 claims hold"));
    // Every row has its six cells: bars inside a cell (|q_i|) are escaped.
    for row in md
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| id "))
    {
        let bars = row
            .match_indices('|')
            .filter(|(i, _)| !row[..*i].ends_with('\\'))
            .count();
        assert_eq!(bars, 7, "{row}");
    }
    let own = r.claims.iter().find(|c| c.id == "barriers-avoid").unwrap();
    assert!(
        !own.holds && own.measured.contains("within limits: true"),
        "{own:?}"
    );
}
