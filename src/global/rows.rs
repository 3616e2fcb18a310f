//! The image's rows in parallel, for every method that traces pixels.

/// Calls `pixel(x, y, rays)` for every pixel of a `width × height` image,
/// rows in parallel, `rays` counting what each casts; each row done
/// advances `progress`. The pixels row-major and the rays cast, or `None`
/// once `progress` is cancelled.
pub(crate) fn trace_rows<T: Send>(
    (width, height): (u32, u32),
    progress: &crate::jobs::Progress,
    pixel: impl Fn(u32, u32, &mut u64) -> T + Sync,
) -> Option<(Vec<T>, u64)> {
    use rayon::prelude::*;
    progress.set_total(u64::from(height));
    let rows: Option<Vec<(Vec<T>, u64)>> = (0..height)
        .into_par_iter()
        .map(|y| {
            if progress.is_cancelled() {
                return None;
            }
            let mut rays = 0;
            let row = (0..width).map(|x| pixel(x, y, &mut rays)).collect();
            progress.advance(1);
            Some((row, rays))
        })
        .collect();
    let rows = rows?;
    let rays = rows.iter().map(|(_, r)| r).sum();
    Some((rows.into_iter().flat_map(|(row, _)| row).collect(), rays))
}
