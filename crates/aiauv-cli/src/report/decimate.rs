//! Which samples of a run the report keeps: a uniform subset, plus every local extreme of the
//! clearances (so the closest approaches survive exactly), the first and last samples and any
//! sample asked for (the contact moment).

/// Sorted, distinct indices into `len` samples: every `ceil(len / target)`-th, the first and the
/// last, `extra`, and every sample where a series of `keep_extremes` has a local minimum or
/// maximum (including the ends of a plateau). Non-finite values are skipped.
pub fn select(
    len: usize,
    target: usize,
    keep_extremes: &[Vec<f64>],
    extra: &[usize],
) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let stride = len.div_ceil(target.max(1)).max(1);
    let mut keep = vec![false; len];
    for i in (0..len).step_by(stride) {
        keep[i] = true;
    }
    keep[len - 1] = true;
    for &i in extra {
        if i < len {
            keep[i] = true;
        }
    }
    for s in keep_extremes {
        let finite: Vec<usize> = (0..s.len().min(len))
            .filter(|&i| s[i].is_finite())
            .collect();
        for w in finite.windows(3) {
            let (a, b, c) = (s[w[0]], s[w[1]], s[w[2]]);
            let (d1, d2) = (b - a, c - b);
            if (d1 < 0.0 && d2 >= 0.0) || (d1 > 0.0 && d2 <= 0.0) || (d1 == 0.0 && d2 != 0.0) {
                keep[w[1]] = true;
            }
        }
        if let (Some(&f), Some(&l)) = (finite.first(), finite.last()) {
            keep[f] = true;
            keep[l] = true;
        }
    }
    (0..len).filter(|&i| keep[i]).collect()
}

/// The series whose extremes decimation keeps: each clearance, when recorded.
pub(super) fn clearance_series(tr: &aiauv_sim::Trajectory) -> Vec<Vec<f64>> {
    let mut extremes: Vec<Vec<f64>> = Vec::new();
    if let Some(d) = tr.layout.derived {
        extremes.extend((0..d.pairs.len()).map(|k| tr.series(d.pair(k))));
        extremes.push(tr.series(d.clearance_min));
        extremes.extend((0..d.n_obstacles).map(|o| tr.series(d.obstacle(o))));
    }
    extremes
}

#[cfg(test)]
mod tests {
    use super::select;

    fn min_max(v: &[f64]) -> (f64, f64) {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            })
    }

    #[test]
    fn keeps_every_extreme_and_the_ends() {
        // A wiggly signal with a sharp dip between two uniform picks.
        let len = 1000;
        let s: Vec<f64> = (0..len)
            .map(|i| {
                let t = i as f64 / 100.0;
                (3.0 * t).sin() + if i == 437 { -5.0 } else { 0.0 }
            })
            .collect();
        let idx = select(len, 50, std::slice::from_ref(&s), &[901]);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(idx.first(), Some(&0));
        assert_eq!(idx.last(), Some(&(len - 1)));
        assert!(idx.contains(&437) && idx.contains(&901));
        let kept: Vec<f64> = idx.iter().map(|&i| s[i]).collect();
        assert_eq!(min_max(&kept), min_max(&s));
        // Far fewer samples than the input: 50 uniform plus the sine's few extremes.
        assert!(idx.len() < 80, "{}", idx.len());
        // Every interior local minimum of the input survives.
        for i in 1..len - 1 {
            if s[i] < s[i - 1] && s[i] <= s[i + 1] {
                assert!(idx.contains(&i), "minimum at {i} dropped");
            }
        }
    }

    #[test]
    fn tolerates_empty_and_nan() {
        assert!(select(0, 10, &[], &[]).is_empty());
        let s = vec![f64::NAN, 1.0, 0.0, f64::NAN, 2.0];
        let idx = select(5, 100, &[s], &[99]);
        assert_eq!(idx, vec![0, 1, 2, 3, 4]);
    }
}
