//! Thinning a polyline for plotting: the smallest and the largest y of each run of
//! consecutive points, in their order, so that spikes one sample wide survive.

/// At most `max_points` (>= 2) of `points`: all of them if they fit, else for each of
/// `max_points / 2` consecutive buckets its lowest and highest point in order.
pub fn min_max(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    if points.len() <= max_points {
        return points.to_vec();
    }
    let bucket = points.len().div_ceil(max_points / 2);
    let mut out = Vec::with_capacity(max_points);
    for chunk in points.chunks(bucket) {
        let (mut lo, mut hi) = (0, 0);
        for (k, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = k;
            }
            if p.1 > chunk[hi].1 {
                hi = k;
            }
        }
        let (first, second) = (lo.min(hi), lo.max(hi));
        out.push(chunk[first]);
        if second != first {
            out.push(chunk[second]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::min_max;

    #[test]
    fn keeps_the_extremes_of_every_bucket_in_order() {
        let mut points: Vec<(f64, f64)> = (0..1000).map(|k| (k as f64, 0.0)).collect();
        points[501].1 = 9.0;
        points[502].1 = -9.0;
        let thin = min_max(&points, 100);
        assert!(thin.len() <= 100);
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(thin.contains(&(501.0, 9.0)) && thin.contains(&(502.0, -9.0)));
        assert_eq!(min_max(&points[..50], 100).len(), 50);
    }
}
