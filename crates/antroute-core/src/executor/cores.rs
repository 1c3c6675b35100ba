//! The cores the process may use: a leaf that the team (how long a waiting thread spins) and the
//! calibration (whether two threads could run at all) both read.

/// The cores the process may use, found once (asking takes 12 us: the affinity mask and the
/// cgroup's quota are read anew on each call).
pub(crate) fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, usize::from))
}
