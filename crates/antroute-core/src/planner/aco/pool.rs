//! Buffers kept between colonies, so that a plan reuses memory instead of taking page faults.

use super::colony::Colony;
use super::space::ColonySpace;

impl<S: ColonySpace<D>, const D: usize> Drop for Colony<'_, S, D> {
    /// Keeps the pheromone arrays for the next colony (`pooled`).
    fn drop(&mut self) {
        for buffer in [
            std::mem::take(&mut self.trail.stored),
            std::mem::take(&mut self.trail.stored_alpha),
            std::mem::take(&mut self.delta),
        ] {
            give_back(buffer);
        }
    }
}

/// Most bytes of buffers `give_back` keeps for later colonies, in all.
pub(super) const POOL_BYTES: usize = 64 << 20;

/// Buffers of finished colonies, for the next ones: a fresh allocation of a few megabytes costs
/// its page faults (one per 4 KiB page, taken by the kernel one at a time), more than filling a
/// kept one again. 256 x 256 cells with 16 headings: three arrays of 8 MiB per plan.
pub(super) static POOL: std::sync::Mutex<Vec<Vec<f64>>> = std::sync::Mutex::new(Vec::new());

/// A vector of `len` elements to be overwritten: a kept buffer if one fits (at least `len`, at
/// most twice as long), else a new one of zeros.
pub(super) fn pooled(len: usize) -> Vec<f64> {
    let reused = {
        let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
        pool.iter()
            .position(|b| (len..=2 * len).contains(&b.capacity()))
            .map(|i| pool.swap_remove(i))
    };
    match reused {
        Some(mut buffer) => {
            buffer.resize(len, 0.0);
            buffer
        }
        None => vec![0.0; len],
    }
}

/// An empty vector with room for `capacity` elements, to be grown: a kept buffer if one fits (at
/// least `capacity`, at most twice), else a new one; nothing is written into it.
pub(super) fn pooled_empty(capacity: usize) -> Vec<f64> {
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    match pool
        .iter()
        .position(|b| (capacity..=2 * capacity).contains(&b.capacity()))
    {
        Some(i) => {
            let mut buffer = pool.swap_remove(i);
            buffer.clear();
            buffer
        }
        None => Vec::with_capacity(capacity),
    }
}

/// Keeps `buffer` for `pooled` while the kept buffers stay within `POOL_BYTES`.
pub(super) fn give_back(buffer: Vec<f64>) {
    let bytes = |b: &Vec<f64>| b.capacity() * std::mem::size_of::<f64>();
    let mut pool = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if bytes(&buffer) > 0 && pool.iter().map(bytes).sum::<usize>() + bytes(&buffer) <= POOL_BYTES {
        pool.push(buffer);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_buffers_have_the_asked_length_and_the_pool_stays_bounded() {
        // other tests' colonies use the pool at the same time: only what holds regardless
        give_back(vec![7.0; 1000]);
        for len in [1, 600, 1000, 1500] {
            assert_eq!(pooled(len).len(), len);
            let empty = pooled_empty(len);
            assert!(empty.is_empty() && empty.capacity() >= len);
        }
        give_back(vec![0.0; POOL_BYTES / 8 + 1]);
        let pool = POOL.lock().unwrap();
        let kept: usize = pool.iter().map(|b| b.capacity() * 8).sum();
        assert!(kept <= POOL_BYTES, "{kept} bytes kept");
    }
}
