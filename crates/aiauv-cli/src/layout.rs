//! What the figures and the report share about where things go: the zoomed clearance band, the
//! pieces of a curve inside a fixed y range, and a place for a reference line's label where no
//! curve runs.

/// The zoomed band of the clearance panels: `[low, top]` (m) with `top` three times the larger of
/// the configured clearance and the closest approach (at least 1 cm, so that a run ending in
/// contact still shows how it came near), `low` the closest approach
/// if negative (a contact), else 0 minus a margin; `None` when the full panel already shows them
/// (its largest value within five times `top`, or no finite sample).
///
/// On obstacle-pipe-filter (closest approach 0.0195 m, filter clearance 0.02 m, curves up to 0.7 m)
/// the band is [−0.006, 0.06] m: both sit at two fifths of the band's height, where the full panel
/// put them within 3 % of its height from its floor.
pub fn clearance_band(series: &[&[f64]], clearance: Option<f64>) -> Option<(f64, f64)> {
    let values = || {
        series
            .iter()
            .flat_map(|s| s.iter().copied())
            .filter(|v| v.is_finite())
    };
    let closest = values().fold(f64::INFINITY, f64::min);
    let largest = values().fold(f64::NEG_INFINITY, f64::max);
    if !closest.is_finite() {
        return None;
    }
    let top = 3.0 * clearance.unwrap_or(0.0).max(closest).max(1e-2);
    if largest <= 5.0 * top {
        return None;
    }
    let low = closest.min(0.0);
    Some((low - 0.1 * (top - low), top))
}

/// The pieces of the polyline `(x, y)` within `lo ≤ y ≤ hi`, each cut where it crosses a bound
/// (the crossing interpolated), so that a curve leaving a zoomed band ends at its edge.
pub fn clip_to_band(points: &[(f64, f64)], lo: f64, hi: f64) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let inside = |y: f64| y >= lo && y <= hi;
    for w in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        // The segment's parameter range within the band.
        let (mut a, mut b) = (0.0_f64, 1.0_f64);
        let dy = y1 - y0;
        for (bound, below) in [(lo, true), (hi, false)] {
            if dy == 0.0 {
                let out = if below { y0 < bound } else { y0 > bound };
                if out {
                    (a, b) = (1.0, 0.0);
                }
                continue;
            }
            let s = (bound - y0) / dy;
            // Entering through the bound when moving inwards, leaving otherwise.
            if (dy > 0.0) == below {
                a = a.max(s);
            } else {
                b = b.min(s);
            }
        }
        if a > b {
            if !current.is_empty() {
                pieces.push(std::mem::take(&mut current));
            }
            continue;
        }
        let at = |s: f64| (x0 + s * (x1 - x0), y0 + s * dy);
        if current.is_empty() || a > 0.0 {
            if !current.is_empty() {
                pieces.push(std::mem::take(&mut current));
            }
            current.push(at(a));
        }
        current.push(at(b));
        if b < 1.0 {
            pieces.push(std::mem::take(&mut current));
        }
    }
    if points.len() == 1 && inside(points[0].1) {
        current.push(points[0]);
    }
    if !current.is_empty() {
        pieces.push(current);
    }
    pieces
}

/// A label box in pixels: left, top, width, height.
pub type Rect = (f64, f64, f64, f64);

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

/// Where to put the label (`w × h` pixels) of a horizontal line at pixel height `y` in a plot
/// `[left, left + width]`: just above or just below the line, at the place among 40 along it where
/// the fewest curve points (pixels) fall inside the box, and never over a label already `placed`;
/// ties go to the right-hand part (the end of a run, where curves have settled) and above.
pub fn label_spot(
    points: &[(f64, f64)],
    y: f64,
    (w, h): (f64, f64),
    (left, width): (f64, f64),
    placed: &[Rect],
) -> Rect {
    let mut best: Option<(usize, Rect)> = None;
    let free = (width - w - 8.0).max(0.0);
    for k in (0..40).rev() {
        let x = left + 4.0 + free * k as f64 / 39.0;
        for top in [y - 3.0 - h, y + 3.0] {
            let rect = (x, top, w, h);
            let mut cost = points
                .iter()
                .filter(|(px, py)| *px >= x && *px <= x + w && *py >= top && *py <= top + h)
                .count();
            if placed.iter().any(|p| overlaps(*p, rect)) {
                cost += 1_000_000;
            }
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, rect));
            }
        }
    }
    best.map_or((left, y - h, w, h), |(_, r)| r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_shows_the_closest_approach_and_the_clearance() {
        let far = [3.0, 1.0, 0.012, 2.0];
        let (lo, hi) = clearance_band(&[&far], Some(0.02)).unwrap();
        assert!((hi - 0.06).abs() < 1e-12);
        assert!(lo < 0.0 && lo > -0.01);
        // A contact: the band reaches below the deepest overlap.
        let hit = [3.0, -0.004];
        let (lo, _) = clearance_band(&[&hit], Some(0.02)).unwrap();
        assert!(lo < -0.004);
        // No configured clearance and a contact: still 3 cm of approach in view.
        let (_, hi) = clearance_band(&[&[3.0, 0.0001]], None).unwrap();
        assert!((hi - 0.03).abs() < 1e-12);
        // Nothing to zoom on when the full panel shows it.
        assert!(clearance_band(&[&[0.05, 0.02]], Some(0.02)).is_none());
        assert!(clearance_band(&[&[f64::NAN]], None).is_none());
    }

    #[test]
    fn clipping_cuts_at_the_band_edges() {
        let pts = [(0.0, 2.0), (1.0, 0.0), (2.0, 2.0), (3.0, 0.5)];
        let pieces = clip_to_band(&pts, -1.0, 1.0);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        let near = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(p, q)| (p.0 - q.0).abs() < 1e-12 && (p.1 - q.1).abs() < 1e-12)
        };
        assert!(
            near(&pieces[0], &[(0.5, 1.0), (1.0, 0.0), (1.5, 1.0)]),
            "{pieces:?}"
        );
        assert!(
            near(&pieces[1], &[(2.0 + 2.0 / 3.0, 1.0), (3.0, 0.5)]),
            "{pieces:?}"
        );
        // Wholly inside: one piece, the points themselves.
        let inner = [(0.0, 0.1), (1.0, 0.2)];
        assert_eq!(clip_to_band(&inner, 0.0, 1.0), vec![inner.to_vec()]);
        // Wholly outside: nothing.
        assert!(clip_to_band(&[(0.0, 5.0), (1.0, 6.0)], 0.0, 1.0).is_empty());
    }

    #[test]
    fn labels_go_where_no_curve_runs_and_never_over_each_other() {
        // A curve along the line on the right half, above and below it.
        let pts: Vec<(f64, f64)> = (0..500)
            .flat_map(|k| {
                let x = 250.0 + k as f64 * 0.5;
                [(x, 95.0), (x, 105.0)]
            })
            .collect();
        let r = label_spot(&pts, 100.0, (60.0, 14.0), (0.0, 500.0), &[]);
        assert!(r.0 + r.2 <= 250.0, "{r:?}");
        let again = label_spot(&pts, 100.0, (60.0, 14.0), (0.0, 500.0), &[r]);
        assert!(!overlaps(r, again), "{r:?} {again:?}");
    }
}
