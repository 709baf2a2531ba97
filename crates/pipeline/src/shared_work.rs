//! Episodes shared out to threads (`skillchain_rl::lanes`): the held-out evaluation that selects a stage's
//! actor and `eval`. Each worker owns a scene; items go to the workers in contiguous runs and the results
//! come back in the items' order, so a result never depends on the number of workers.
use skillchain_rl::lanes::Lanes;

/// Workers for `items` items: `threads`, 0 = one per core, never more than the items, at least one.
pub fn worker_count(threads: usize, items: usize) -> usize {
    let threads = if threads == 0 { std::thread::available_parallelism().map_or(1, std::num::NonZero::get) } else { threads };
    threads.min(items).max(1)
}

/// Lanes for `workers` workers: the calling thread and `workers - 1` helpers.
pub fn lanes_for(workers: usize) -> Lanes {
    Lanes::with_helpers(workers.saturating_sub(1))
}

/// `f(worker, item)` for every item, in the items' order; the first error is returned.
///
/// # Errors
/// The first error of `f`, in the items' order.
pub fn map_in_order<W: Send, T: Sync, R: Send, E: Send>(lanes: &Lanes, workers: &mut [W], items: &[T], f: &(dyn Fn(&mut W, &T) -> Result<R, E> + Sync)) -> Result<Vec<R>, E> {
    let per_worker = items.len().div_ceil(workers.len().max(1)).max(1);
    let mut shares: Vec<(&mut W, &[T], Option<Result<Vec<R>, E>>)> = workers.iter_mut().zip(items.chunks(per_worker)).map(|(w, chunk)| (w, chunk, None)).collect();
    lanes.run(&mut shares, &|_, (w, chunk, out)| *out = Some(chunk.iter().map(|item| f(w, item)).collect()));
    let mut results = Vec::with_capacity(items.len());
    for (_, _, out) in shares {
        results.extend(out.expect("every share ran")?);
    }
    Ok(results)
}
