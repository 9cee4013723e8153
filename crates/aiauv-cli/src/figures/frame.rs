//! The window of a panel: the times and values it shows.

use crate::panels::{Panel, symlog};

/// The window a panel shows: times `t0..t1`, values `ylo..yhi` (after the symlog transform when
/// the panel has one).
pub(super) struct Frame {
    pub t0: f64,
    pub t1: f64,
    pub ylo: f64,
    pub yhi: f64,
    pub symlog: bool,
}

impl Frame {
    /// A value as plotted.
    pub fn tr(&self, v: f64) -> f64 {
        if self.symlog { symlog(v) } else { v }
    }

    /// Whether time `t` is within the window.
    pub fn shows(&self, t: f64) -> bool {
        t >= self.t0 - 1e-12 && t <= self.t1 + 1e-12
    }

    /// The window of panel `p` over the samples at times `t`: its own window and limits, else
    /// the data's, padded, with the reference lines near the data in view.
    pub fn of(t: &[f64], p: &Panel) -> Self {
        let (t0, t1) = p.window.unwrap_or((
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(1.0),
        ));
        let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
        let mut f = Frame {
            t0,
            t1,
            ylo: 0.0,
            yhi: 0.0,
            symlog: p.symlog,
        };
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in &p.series {
            for (k, v) in c.values.iter().enumerate() {
                let v = f.tr(*v);
                if v.is_finite() && f.shows(t[k]) {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        // Reference lines near the data stay visible (within 35 % of the span beyond it).
        let span = (hi - lo).max(1e-12);
        for r in &p.refs {
            let v = f.tr(r.value);
            if v.is_finite() && v >= lo - 0.35 * span && v <= hi + 0.35 * span {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        if hi - lo < 1e-12 {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        let pad = 0.06 * (hi - lo);
        (f.ylo, f.yhi) = p.ylim.unwrap_or((lo - pad, hi + pad));
        f
    }
}
