//! Fewer points for the same picture: a 100 Hz log has far more rows than a figure has pixel
//! columns, so each series keeps, per column, its first, lowest, highest and last point (every
//! peak stays), and a trajectory keeps a point only when it has moved a visible distance.

/// Pixel columns a time series is thinned to (about a figure's width).
pub const COLUMNS: usize = 900;

/// The finite runs of `(t, v)`: a value that is not finite (an angle undefined at rest) breaks
/// the line, as a gap.
pub fn segments(points: impl IntoIterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for (t, v) in points {
        if t.is_finite() && v.is_finite() {
            if !open {
                out.push(Vec::new());
                open = true;
            }
            if let Some(run) = out.last_mut() {
                run.push((t, v));
            }
        } else {
            open = false;
        }
    }
    out
}

/// `run` (in time order) thinned to at most four points per column of `columns` across
/// `t0..t1`: in each, the first, the lowest, the highest and the last, in time order.
pub fn envelope(run: &[(f64, f64)], (t0, t1): (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    if run.len() <= 4 * columns || t1 <= t0 {
        return run.to_vec();
    }
    let column = |t: f64| (((t - t0) / (t1 - t0) * columns as f64) as usize).min(columns - 1);
    let mut out = Vec::with_capacity(4 * columns);
    let mut start = 0;
    while start < run.len() {
        let c = column(run[start].0);
        let mut end = start + 1;
        while end < run.len() && column(run[end].0) == c {
            end += 1;
        }
        let bucket = &run[start..end];
        let by_value =
            |a: &&(usize, &(f64, f64)), b: &&(usize, &(f64, f64))| a.1.1.total_cmp(&b.1.1);
        let indexed: Vec<(usize, &(f64, f64))> = bucket.iter().enumerate().collect();
        let low = indexed.iter().min_by(by_value).map_or(0, |p| p.0);
        let high = indexed.iter().max_by(by_value).map_or(0, |p| p.0);
        let mut keep = [0, low, high, bucket.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(bucket[k]);
                last = k;
            }
        }
        start = end;
    }
    out
}

/// The points of a path (in order) at least `step` apart from the last one kept; the first and
/// the last are always kept.
pub fn path<P: Copy>(points: &[P], step: f64, distance: impl Fn(&P, &P) -> f64) -> Vec<P> {
    let mut out: Vec<P> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let far = out.last().is_none_or(|last| distance(last, p) >= step);
        if far || i + 1 == points.len() {
            out.push(*p);
        }
    }
    out
}
