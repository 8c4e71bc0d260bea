//! Pixel comparison for golden-image tests: how many pixels differ beyond a
//! tolerance, the worst difference, and an amplified difference image.

/// The result of comparing two RGBA8 images of the same size.
pub struct Comparison {
    /// Pixels where some compared channel differs by more than the tolerance.
    pub missing: usize,
    /// The largest channel difference seen.
    pub worst: i32,
    /// Differences × 8 as grey RGBA8, for a failure report.
    pub diff: Vec<u8>,
}

/// Compares the first `channels` channels of each RGBA8 pixel.
pub fn compare(actual: &[u8], expected: &[u8], channels: usize, tolerance: i32) -> Comparison {
    let mut missing = 0usize;
    let mut worst = 0i32;
    let mut diff = vec![0u8; actual.len()];
    for (i, (a, b)) in actual.chunks(4).zip(expected.chunks(4)).enumerate() {
        let d = (0..channels)
            .map(|c| (a[c] as i32 - b[c] as i32).abs())
            .max()
            .unwrap_or(0);
        worst = worst.max(d);
        if d > tolerance {
            missing += 1;
        }
        let v = (d * 8).min(255) as u8;
        diff[i * 4..i * 4 + 4].copy_from_slice(&[v, v, v, 255]);
    }
    Comparison {
        missing,
        worst,
        diff,
    }
}
