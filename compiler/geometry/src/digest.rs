//! Content digests: 128 bits that stand for a value in a memo key (the verified-move memo
//! [`crate::path::memo`], the verifier's per-step memo). Two values with the same digest are taken to be the same
//! value; the digest feeds every bit of every number (`f64::to_bits`), so values that differ
//! in any bit differ in their digest but for a 2⁻¹²⁸ chance.

use crate::collision::{LinkShape, Primitive};
use crate::pose::Pose;
use siphasher::sip128::{Hasher128, SipHasher13};
use std::hash::Hasher;

/// A digest being built: a 128-bit SipHash-1-3 with fixed keys (the same value gives the
/// same digest in every process and on every machine).
pub struct Digest(SipHasher13);

impl Digest {
    /// A new digest of a value of the kind `tag` (so a box and a sphere of the same numbers
    /// differ).
    pub fn new(tag: &str) -> Digest {
        let mut d = Digest(SipHasher13::new_with_keys(
            0x726f_626f_7463,
            0x6469_6765_7374,
        ));
        d.str(tag);
        d
    }

    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.0.write(b);
        self
    }

    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.0.write_u64(v);
        self
    }

    pub fn u128(&mut self, v: u128) -> &mut Self {
        self.0.write_u128(v);
        self
    }

    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.u64(v.to_bits())
    }

    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
        self
    }

    pub fn str(&mut self, s: &str) -> &mut Self {
        self.u64(s.len() as u64);
        self.0.write(s.as_bytes());
        self
    }

    /// A pose by its translation and its quaternion's four numbers.
    pub fn pose(&mut self, p: &Pose) -> &mut Self {
        let t = &p.translation.vector;
        let q = p.rotation.coords;
        for v in [t.x, t.y, t.z, q.w, q.x, q.y, q.z] {
            self.f64(v);
        }
        self
    }

    /// A solid by its kind and sizes; a mesh by its own digest
    /// ([`crate::mesh::MeshSolid::digest`]).
    pub fn primitive(&mut self, p: &Primitive) -> &mut Self {
        match p {
            Primitive::Box { half_extents } => self.u64(1).f64s(half_extents),
            Primitive::Cylinder {
                radius,
                half_length,
            } => self.u64(2).f64(*radius).f64(*half_length),
            Primitive::Capsule {
                radius,
                half_length,
            } => self.u64(3).f64(*radius).f64(*half_length),
            Primitive::Sphere { radius } => self.u64(4).f64(*radius),
            Primitive::Mesh(m) => self.u64(5).u128(m.0.digest),
        }
    }

    /// Shapes and their poses, in order (names are not part of a shape).
    pub fn shapes(&mut self, shapes: &[LinkShape]) -> &mut Self {
        self.u64(shapes.len() as u64);
        for s in shapes {
            self.primitive(&s.primitive).pose(&s.pose);
        }
        self
    }

    pub fn finish(&self) -> u128 {
        self.0.finish128().as_u128()
    }
}

/// Text (`write!`) goes into the digest as its bytes.
impl std::fmt::Write for Digest {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.bytes(s.as_bytes());
        Ok(())
    }
}

/// A serialiser's output (`serde_json::to_writer`) goes into the digest as its bytes.
impl std::io::Write for Digest {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
