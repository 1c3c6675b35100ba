//! A fast hasher for the searches' small integer keys (the standard one is built against hostile
//! keys, which these are not): multiply and rotate, as rustc's `FxHasher`. The fleet's label
//! searches and the colony's reservation mask key their maps with it.

/// The hasher (see the module).
#[derive(Default, Clone, Copy)]
pub struct FxHasher(u64);

impl std::hash::Hasher for FxHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u32(&mut self, v: u32) {
        self.write_u64(u64::from(v));
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
}

/// The `BuildHasher` of `FxHasher`, for `HashMap`'s third parameter.
pub type Fx = std::hash::BuildHasherDefault<FxHasher>;
