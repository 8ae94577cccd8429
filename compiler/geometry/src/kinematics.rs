//! Forward kinematics, the geometric Jacobian and Yoshikawa's manipulability of any serial
//! chain read from URDF.

use crate::lanes::{LaneMask, Lanes, Real};
use crate::model::{JointKind, RobotModel};
use crate::pose::{axis_rotation, Pose};
use nalgebra::{Matrix3, Matrix6, Matrix6xX, Translation3, Vector3};
use std::fmt;

/// Why a kinematic query could not be answered.
#[derive(Debug, Clone, PartialEq)]
pub enum KinError {
    /// The joint vector has the wrong length.
    WrongJointCount {
        /// Joints of the robot.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    NonFinite {
        /// Index of the joint (0-based).
        joint: usize,
    },
}

impl fmt::Display for KinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KinError::WrongJointCount { expected, got } => {
                write!(
                    f,
                    "the robot has {expected} joints, {got} values were given"
                )
            }
            KinError::NonFinite { joint } => {
                write!(f, "joint {} is not a finite number", joint + 1)
            }
        }
    }
}

impl std::error::Error for KinError {}

/// A rigid transform as a rotation matrix and a translation: the form the hot paths (IK
/// re-checks, the numeric solver, the Jacobian) compute forward kinematics in, because
/// composing it is plain 3×3 and 3-vector arithmetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// Rotation.
    pub r: Matrix3<f64>,
    /// Translation.
    pub p: Vector3<f64>,
}

impl Frame {
    pub(crate) fn from_pose(pose: &Pose) -> Frame {
        Frame {
            r: *pose.rotation.to_rotation_matrix().matrix(),
            p: pose.translation.vector,
        }
    }

    /// Distance to `other`: (translation in m, rotation angle in rad). The angle is
    /// `atan2(|vee(M − Mᵀ)|, tr M − 1)` of `M = Rᵀ·R_other`, exact to rounding at every
    /// angle (unlike `acos` of the trace, which cannot resolve angles below ~1e-8 rad).
    pub(crate) fn distance(&self, other: &Frame) -> (f64, f64) {
        let dp = (other.p - self.p).norm();
        let m = self.r.transpose() * other.r;
        let vee = Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
        let da = vee.norm().atan2(m.trace() - 1.0);
        (dp, da)
    }
}

/// The partial products of the last query of [`RobotModel::fk_recheck`]:
/// `frames[k]` is the frame after joints `1..=k` of `q`, valid for `k ≤ valid`; and per
/// joint the sine and cosine of the last value it was evaluated at (the branches of one
/// closed-form query share many joint values, and the configuration flags read them too).
pub(crate) struct SharedFk {
    q: [f64; 6],
    frames: [Frame; 7],
    valid: usize,
    sc_bits: [u64; 6],
    sc: [(f64, f64); 6],
}

impl SharedFk {
    pub(crate) fn new() -> SharedFk {
        let id = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        SharedFk {
            q: [0.0; 6],
            frames: [id; 7],
            valid: 0,
            sc_bits: [0.0f64.to_bits(); 6],
            sc: [crate::trig::sin_cos(0.0); 6],
        }
    }

    /// `trig::sin_cos(v)` for joint `k`, remembered for the next call with the same value.
    #[inline]
    pub(crate) fn sin_cos(&mut self, k: usize, v: f64) -> (f64, f64) {
        if self.sc_bits[k] != v.to_bits() {
            self.sc[k] = crate::trig::sin_cos(v);
            self.sc_bits[k] = v.to_bits();
        }
        self.sc[k]
    }
}

/// What an IK solution's flange may differ from the target by, in the form
/// [`Frame::within`] tests cheaply: the squared distance and the squared tangent of the
/// angle (computed once per query).
#[derive(Clone)]
pub(crate) struct FrameTolerance {
    dp2: f64,
    da: f64,
    tan2: f64,
}

impl FrameTolerance {
    pub(crate) fn new(position_m: f64, angle_rad: f64) -> FrameTolerance {
        FrameTolerance {
            dp2: position_m * position_m,
            da: angle_rad,
            // Below a quarter turn tan is increasing and finite; above, `within` falls back
            // to the angle itself.
            tan2: if (0.0..std::f64::consts::FRAC_PI_4).contains(&angle_rad) {
                angle_rad.tan().powi(2)
            } else {
                f64::NAN
            },
        }
    }
}

impl Frame {
    /// Whether `other` is within `tol` of `self`: the criterion of [`Frame::distance`]
    /// (`|Δp| ≤ dp` and `atan2(|vee(M − Mᵀ)|, tr M − 1) ≤ da`, `M = Rᵀ·R_other`) without its
    /// square root and arc tangent. For `da < π/4` the angle test is exactly
    /// `tr M − 1 ≥ 0 ∧ |vee|² ≤ (tr M − 1)²·tan² da`; only `tr M` and the three differences
    /// of `vee` are formed, not all of `M`.
    #[inline]
    pub(crate) fn within(&self, other: &Frame, tol: &FrameTolerance) -> bool {
        let d = other.p - self.p;
        // One comparison, which NaN fails too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d.norm_squared() <= tol.dp2) {
            return false;
        }
        let (x, vv) = rotation_terms(&self.r.data.0, &other.r.data.0);
        if tol.tan2.is_nan() {
            return vv.sqrt().atan2(x) <= tol.da;
        }
        x >= 0.0 && vv <= x * x * tol.tan2
    }
}

/// `(tr M − 1, |vee(M − Mᵀ)|²)` of `M = Aᵀ·B` for rotations given by their columns, the two
/// quantities of [`Frame::within`]'s angle test, forming only the trace and the three
/// differences of `vee`: `M[i][j] = (column i of A)·(column j of B)`. On `f64` for one
/// frame, on [`Lanes`] for one per lane.
#[inline(always)]
fn rotation_terms<T: Real>(a: &[[T; 3]; 3], b: &[[T; 3]; 3]) -> (T, T) {
    let dot = |u: &[T; 3], v: &[T; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let x = dot(&a[0], &b[0]) + dot(&a[1], &b[1]) + dot(&a[2], &b[2]) - 1.0;
    let v0 = dot(&a[2], &b[1]) - dot(&a[1], &b[2]);
    let v1 = dot(&a[0], &b[2]) - dot(&a[2], &b[0]);
    let v2 = dot(&a[1], &b[0]) - dot(&a[0], &b[1]);
    (x, v0 * v0 + v1 * v1 + v2 * v2)
}

/// Frames computed together, one per lane ([`Lanes`]): the forward kinematics of four
/// closed-form branches. The layout is [`Frame`]'s: `r[col][row]`, `p[row]`.
#[derive(Clone, Copy)]
pub(crate) struct Frames<L> {
    r: [[L; 3]; 3],
    p: [L; 3],
}

impl<L: Lanes> Frames<L> {
    /// `f` in every lane.
    #[inline(always)]
    pub(crate) fn splat(f: &Frame) -> Frames<L> {
        // Written out (no array `map`, which is not always inlined).
        let m = &f.r.data.0;
        Frames {
            r: [splat3(&m[0]), splat3(&m[1]), splat3(&m[2])],
            p: splat3(&[f.p.x, f.p.y, f.p.z]),
        }
    }

    /// Per lane (bit `i` for lane `i`), [`Frame::within`]`(lane, other, tol)` (`other` in
    /// every lane): the same operations in the same order, so the same answer.
    #[inline(always)]
    pub(crate) fn within(&self, other: &Frames<L>, tol: &FrameTolerance) -> u32 {
        if tol.tan2.is_nan() {
            return (0..L::N)
                .map(|i| u32::from(self.lane_frame(i).within(&other.lane_frame(i), tol)) << i)
                .sum();
        }
        let d = [
            other.p[0] - self.p[0],
            other.p[1] - self.p[1],
            other.p[2] - self.p[2],
        ];
        let (x, vv) = rotation_terms(&self.r, &other.r);
        // `norm_squared` of the scalar test: (d₀² + d₁²) + d₂².
        let near = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).le(L::splat(tol.dp2));
        near.and(x.ge(L::splat(0.0)))
            .and(vv.le(x * x * tol.tan2))
            .bits()
    }

    /// The frame of lane `i`.
    pub(crate) fn lane_frame(&self, i: usize) -> Frame {
        let r = self.r.map(|col| col.map(|v| v.lane(i)));
        Frame {
            r: Matrix3::from_data(nalgebra::ArrayStorage(r)),
            p: Vector3::new(self.p[0].lane(i), self.p[1].lane(i), self.p[2].lane(i)),
        }
    }
}

/// A rotation that maps each coordinate axis onto a coordinate axis: `R·e_m = sign[m]·e_to[m]`.
/// Multiplying by it moves and negates columns, exactly.
#[derive(Debug, Clone, Copy)]
struct SignedPermutation {
    to: [usize; 3],
    sign: [f64; 3],
}

/// Entries of a joint origin's rotation within this of 0 or ±1 are taken as exactly 0 or ±1
/// ([`SignedPermutation::of`]). The shipped URDFs write quarter turns as
/// `rpy="1.5707963267948966 …"`, the double nearest π/2, and the quaternion and matrix built
/// from it carry its cosine 6.1e-17 and products of such as their zeros (|residue| ≤ 2.3e-16
/// in the shipped models). 1e-14 rad of rotation moves a point at 1 m by 1e-14 m, five
/// orders of magnitude below the 1e-9 every IK solution is re-checked to.
pub(crate) const STRUCTURAL_ZERO: f64 = 1e-14;

impl SignedPermutation {
    /// `r` as a signed permutation, if it is one up to [`STRUCTURAL_ZERO`], with the largest
    /// residue (distance of an entry from its exact 0 or ±1).
    fn of(r: &Matrix3<f64>) -> Option<(SignedPermutation, f64)> {
        let mut to = [0; 3];
        let mut sign = [0.0; 3];
        let mut residue: f64 = 0.0;
        let mut used = [false; 3];
        for m in 0..3 {
            let col = r.column(m);
            let row = (0..3).max_by(|&a, &b| col[a].abs().total_cmp(&col[b].abs()))?;
            if used[row] {
                return None;
            }
            used[row] = true;
            to[m] = row;
            sign[m] = col[row].signum();
            for (i, v) in col.iter().enumerate() {
                let exact = if i == row { sign[m] } else { 0.0 };
                residue = residue.max((v - exact).abs());
            }
        }
        (residue <= STRUCTURAL_ZERO).then_some((SignedPermutation { to, sign }, residue))
    }

    /// `t·R`.
    #[inline]
    fn right_of(&self, t: &Matrix3<f64>) -> Matrix3<f64> {
        let m = &t.data.0;
        let col = |k: usize| {
            let (c, s) = (&m[self.to[k]], self.sign[k]);
            [c[0] * s, c[1] * s, c[2] * s]
        };
        Matrix3::from_data(nalgebra::ArrayStorage([col(0), col(1), col(2)]))
    }
}

/// A revolute joint of the [`ExactChain`], acting on the chain's stored frame `S = T·Q`
/// (`T` the true frame, `Q` a signed permutation fixed per joint at load time): the joint
/// moves the frame's origin by `offset` (the joint origin's translation in `S`'s columns,
/// usually along one of them) and turns two of `S`'s columns in place,
/// `col_i ← cos θ·col_i + sign·sin θ·col_j`, `col_j ← cos θ·col_j − sign·sin θ·col_i`.
///
/// Why the permuted frame: the joint's local rotation is `R_o·Rot(e_a, ±θ)` with `R_o` a
/// signed permutation `P`; with `Q_k = Pᵀ·Q_{k−1}`, `S_k = S_{k−1}·Rot(e_a′, ±θ)` where
/// `e_a′ = ±Q_{k−1}ᵀ·P·e_a`, so the permutations are applied once, at load time, and a joint
/// costs 12 multiplications and 6 additions of its rotation plus 3 of each per nonzero
/// offset component — instead of a dense 3×3 product. Moving and negating columns is exact,
/// so `S` is the true frame computed with the structural zeros exact, its columns permuted
/// and negated; the flange offset is taken into `S`'s columns the same way (`Q_nᵀ·F`).
#[derive(Debug, Clone, Copy)]
struct PlaneJoint {
    offset: Offset,
    /// The offset's three components in the stored frame's columns (zeros where `offset`
    /// says there are none).
    o: [f64; 3],
    plane: Plane,
    sign: f64,
}

/// The two columns `(i, j)` a [`PlaneJoint`] turns: (x, y), (y, z) or (z, x).
#[derive(Debug, Clone, Copy)]
enum Plane {
    Xy,
    Yz,
    Zx,
}

/// Where a joint origin's translation lies in the stored frame's columns: nowhere, along
/// one of them (the usual case), or anywhere (its components are [`PlaneJoint::o`]).
#[derive(Debug, Clone, Copy)]
enum Offset {
    Zero,
    Column0,
    Column1,
    Column2,
    General,
}

impl PlaneJoint {
    /// Moves `t` (the stored frame of the parent body) through this joint at the angle
    /// whose sine and cosine are given.
    #[inline(always)]
    fn advance(&self, t: &mut Frame, (s, c): (f64, f64)) {
        let m = &mut t.r.data.0;
        let o = &self.o;
        // The offset's nonzero components only (the others would add exact zeros).
        let along = |col: &[f64; 3], v: f64| Vector3::new(col[0] * v, col[1] * v, col[2] * v);
        match self.offset {
            Offset::Zero => {}
            Offset::Column0 => t.p += along(&m[0], o[0]),
            Offset::Column1 => t.p += along(&m[1], o[1]),
            Offset::Column2 => t.p += along(&m[2], o[2]),
            Offset::General => {
                let r = Matrix3::from_data(nalgebra::ArrayStorage(*m));
                t.p += mul3v(&r, &Vector3::new(o[0], o[1], o[2]));
            }
        }
        let s = s * self.sign;
        match self.plane {
            Plane::Xy => turn::<0, 1, f64>(m, s, c),
            Plane::Yz => turn::<1, 2, f64>(m, s, c),
            Plane::Zx => turn::<2, 0, f64>(m, s, c),
        }
    }

    /// [`PlaneJoint::advance`] on a frame per lane (lane by lane the same operations):
    /// [`PlaneJoint::advance_lanes_as`] for this joint's shape, chosen at run time.
    #[inline(always)]
    fn advance_lanes<L: Lanes>(&self, t: &mut Frames<L>, s: L, c: L) {
        macro_rules! by_code {
            ($($code:literal)*) => {
                match self.code() {
                    $($code => self.advance_lanes_as::<$code, L>(t, s, c),)*
                    // 14, the last code: a general offset in the (z, x) plane.
                    _ => self.advance_lanes_as::<14, L>(t, s, c),
                }
            };
        }
        by_code!(0 1 2 3 4 5 6 7 8 9 10 11 12 13)
    }
}

/// A [`PlaneJoint`]'s shape as one number, `5·plane + offset kind` (planes Xy, Yz, Zx as 0, 1,
/// 2; offsets Zero, Column0–2, General as 0–4): the const parameter of its specialised
/// kernel ([`PlaneJoint::advance_lanes_as`]).
const fn joint_code(plane: u8, offset: u8) -> u8 {
    5 * plane + offset
}

impl PlaneJoint {
    fn code(&self) -> u8 {
        let plane = match self.plane {
            Plane::Xy => 0,
            Plane::Yz => 1,
            Plane::Zx => 2,
        };
        let offset = match self.offset {
            Offset::Zero => 0,
            Offset::Column0 => 1,
            Offset::Column1 => 2,
            Offset::Column2 => 3,
            Offset::General => 4,
        };
        joint_code(plane, offset)
    }

    /// [`PlaneJoint::advance_lanes`] for a joint whose [`PlaneJoint::code`] is `CODE`: the same
    /// operations in the same order, with the offset's kind and the plane resolved at compile
    /// time, so a chain of them keeps its frame in registers.
    #[inline(always)]
    fn advance_lanes_as<const CODE: u8, L: Lanes>(&self, t: &mut Frames<L>, s: L, c: L) {
        let (m, p) = (&mut t.r, &mut t.p);
        let o = &self.o;
        match CODE % 5 {
            0 => {}
            k @ 1..=3 => {
                let col = (k - 1) as usize;
                let v = o[col];
                for i in 0..3 {
                    p[i] = p[i] + m[col][i] * v;
                }
            }
            _ => {
                let d = rotated(m, o);
                for i in 0..3 {
                    p[i] = p[i] + d[i];
                }
            }
        }
        let s = s * self.sign;
        match CODE / 5 {
            0 => turn::<0, 1, L>(m, s, c),
            1 => turn::<1, 2, L>(m, s, c),
            _ => turn::<2, 0, L>(m, s, c),
        }
    }
}

/// Joints 2–6 of an [`ExactChain`] of one shape, on a frame per lane, then the flange: the
/// chain's [`RobotModel::fk_lanes`] after joint 1 with every joint's kernel chosen at compile
/// time ([`PlaneJoint::advance_lanes_as`]; `F` the flange permutation, [`flange_code`]), so the
/// frame stays in registers.
#[inline(always)]
fn tail_as<
    const J1: u8,
    const J2: u8,
    const J3: u8,
    const J4: u8,
    const J5: u8,
    const F: u8,
    L: Lanes,
>(
    ex: &ExactChain,
    frame1: &Frames<L>,
    sc: &[(L, L); 6],
) -> Frames<L> {
    let j = &ex.joints[..6];
    let mut t = *frame1;
    j[1].advance_lanes_as::<J1, L>(&mut t, sc[1].0, sc[1].1);
    j[2].advance_lanes_as::<J2, L>(&mut t, sc[2].0, sc[2].1);
    j[3].advance_lanes_as::<J3, L>(&mut t, sc[3].0, sc[3].1);
    j[4].advance_lanes_as::<J4, L>(&mut t, sc[4].0, sc[4].1);
    j[5].advance_lanes_as::<J5, L>(&mut t, sc[5].0, sc[5].1);
    ex.flange_of_lanes_as::<F, L>(&t)
}

/// The flange's signed permutation as a number: `to` as one of the six permutations (0–5,
/// in [`FLANGE_PERMUTATIONS`] order), 6 when the flange rotation is no signed permutation.
const fn flange_code(to: [usize; 3]) -> u8 {
    let mut k = 0;
    while k < 6 {
        let p = FLANGE_PERMUTATIONS[k];
        if p[0] == to[0] && p[1] == to[1] && p[2] == to[2] {
            return k as u8;
        }
        k += 1;
    }
    6
}

const FLANGE_PERMUTATIONS: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

// The planes of [`joint_code`].
const XY: u8 = 0;
const YZ: u8 = 1;
const ZX: u8 = 2;

/// A chain shape compiled into a specialised kernel ([`tail_as`]): joints 2–6 (their
/// [`PlaneJoint::code`]s) and the flange ([`flange_code`]). The shapes are those of the
/// shipped 6-axis robots (any URDF of the same shape, e.g. another UR e-Series size, uses
/// them too); a chain of another shape takes the general loop ([`PlaneJoint::advance_lanes`]),
/// with the same results.
#[derive(Debug, Clone, Copy)]
enum ChainShape {
    /// UR e-Series (ur5e.urdf).
    UrE,
    /// ABB IRB 140 (abb_irb140.urdf).
    Irb140,
}

const UR_E: [u8; 6] = [
    joint_code(ZX, 3),
    joint_code(ZX, 1),
    joint_code(ZX, 1),
    joint_code(XY, 2),
    joint_code(ZX, 3),
    flange_code([0, 2, 1]),
];
const IRB140: [u8; 6] = [
    joint_code(ZX, 4),
    joint_code(ZX, 3),
    joint_code(YZ, 0),
    joint_code(ZX, 1),
    joint_code(YZ, 1),
    flange_code([2, 1, 0]),
];

impl ChainShape {
    const ALL: [(ChainShape, [u8; 6]); 2] = [(ChainShape::UrE, UR_E), (ChainShape::Irb140, IRB140)];

    /// The shape of joints 2–6 (`joints`) and the flange (`flange`, a [`flange_code`]), if
    /// it has a kernel.
    fn of(joints: &[PlaneJoint], flange: u8) -> Option<ChainShape> {
        ChainShape::ALL.iter().find_map(|(shape, code)| {
            (joints.len() == 5
                && joints.iter().zip(code).all(|(j, &c)| j.code() == c)
                && code[5] == flange)
                .then_some(*shape)
        })
    }

    /// [`tail_as`] for this shape (inlined into the caller: the closed-form solver is
    /// compiled once per instruction set, see `ik::closed::solve`).
    #[inline(always)]
    fn tail<L: Lanes>(self, ex: &ExactChain, frame1: &Frames<L>, sc: &[(L, L); 6]) -> Frames<L> {
        const U: [u8; 6] = UR_E;
        const I: [u8; 6] = IRB140;
        match self {
            ChainShape::UrE => {
                tail_as::<{ U[0] }, { U[1] }, { U[2] }, { U[3] }, { U[4] }, { U[5] }, L>(
                    ex, frame1, sc,
                )
            }
            ChainShape::Irb140 => {
                tail_as::<{ I[0] }, { I[1] }, { I[2] }, { I[3] }, { I[4] }, { I[5] }, L>(
                    ex, frame1, sc,
                )
            }
        }
    }
}

/// `v` in every lane.
#[inline(always)]
fn splat3<L: Lanes>(v: &[f64; 3]) -> [L; 3] {
    [L::splat(v[0]), L::splat(v[1]), L::splat(v[2])]
}

/// `s·c` for a column `c`.
#[inline(always)]
fn scaled<L: Lanes>(c: &[L; 3], s: f64) -> [L; 3] {
    [c[0] * s, c[1] * s, c[2] * s]
}

/// `M·v` for a rotation given by its columns (row `i`: `(M₀ᵢ·v₀ + M₁ᵢ·v₁) + M₂ᵢ·v₂`).
#[inline(always)]
fn rotated<L: Lanes>(m: &[[L; 3]; 3], v: &[f64; 3]) -> [L; 3] {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// `col_i ← c·col_i + s·col_j`, `col_j ← c·col_j − s·col_i` (the columns fixed at compile
/// time, so no bounds checks and no stores beyond the six entries).
#[inline(always)]
fn turn<const I: usize, const J: usize, T: Real>(m: &mut [[T; 3]; 3], s: T, c: T) {
    let (u, w) = (m[I], m[J]);
    m[I] = [
        u[0] * c + w[0] * s,
        u[1] * c + w[1] * s,
        u[2] * c + w[2] * s,
    ];
    m[J] = [
        w[0] * c - u[0] * s,
        w[1] * c - u[1] * s,
        w[2] * c - u[2] * s,
    ];
}

/// A signed permutation as an exact matrix (entries 0 and ±1), if `r` is one up to
/// [`STRUCTURAL_ZERO`], and the largest residue.
fn exact_permutation(r: &Matrix3<f64>) -> Option<(Matrix3<f64>, f64)> {
    let (p, residue) = SignedPermutation::of(r)?;
    let mut m = Matrix3::zeros();
    for k in 0..3 {
        m[(p.to[k], k)] = p.sign[k];
    }
    Some((m, residue))
}

/// The index and sign of `v`'s one nonzero entry, if it is a signed unit axis up to
/// [`STRUCTURAL_ZERO`], and the largest residue.
fn exact_axis(v: &Vector3<f64>) -> Option<(usize, f64, f64)> {
    let k = (0..3).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))?;
    let sign = v[k].signum();
    let residue = (0..3)
        .map(|i| (v[i] - if i == k { sign } else { 0.0 }).abs())
        .fold(0.0, f64::max);
    (residue <= STRUCTURAL_ZERO).then_some((k, sign, residue))
}

/// The chain with the structural zeros of its joint origins made exact: what the closed-form
/// IK re-checks its branches with ([`RobotModel::fk_recheck`]). Derived from the URDF joints
/// at load time, used only when every joint is revolute about a coordinate axis of its
/// frame with an origin rotation that is a signed permutation (up to [`STRUCTURAL_ZERO`]),
/// and only if it agrees with the URDF's forward kinematics ([`RobotModel::fk`]) on probe
/// configurations ([`RobotModel::check_exact_chain`]).
#[derive(Debug, Clone)]
pub(crate) struct ExactChain {
    joints: Vec<PlaneJoint>,
    /// The shape of this 6-joint chain, when it has a compiled kernel.
    shape: Option<ChainShape>,
    /// The flange offset in the last stored frame (`Q_nᵀ·F`), its rotation as a signed
    /// permutation when it is one.
    flange_perm: Option<SignedPermutation>,
    flange: Frame,
    /// The largest structural residue set to zero (≤ [`STRUCTURAL_ZERO`]).
    pub(crate) residue: f64,
}

impl ExactChain {
    fn new(joints: &[crate::model::Joint], flange_offset: &Pose) -> Option<ExactChain> {
        let mut residue: f64 = 0.0;
        let mut q = Matrix3::<f64>::identity();
        let mut out = Vec::with_capacity(joints.len());
        for j in joints {
            if j.kind != JointKind::Revolute {
                return None;
            }
            let o = Frame::from_pose(&j.origin);
            let (p, r1) = exact_permutation(&o.r)?;
            let (a, sigma, r2) = exact_axis(&j.axis.into_inner())?;
            residue = residue.max(r1).max(r2);
            // Products and transposes of exact signed permutations are exact.
            let qt = q.transpose();
            let g = qt * p;
            let axis = g.column(a) * sigma;
            let (a2, sign, _) = exact_axis(&axis.into_owned())?;
            let o2 = qt * o.p;
            let nonzero: Vec<usize> = (0..3).filter(|&k| o2[k] != 0.0).collect();
            let offset = match nonzero.as_slice() {
                [] => Offset::Zero,
                [0] => Offset::Column0,
                [1] => Offset::Column1,
                [2] => Offset::Column2,
                _ => Offset::General,
            };
            out.push(PlaneJoint {
                offset,
                o: [o2[0], o2[1], o2[2]],
                // The plane normal to the (permuted) axis a2, in cyclic order.
                plane: match a2 {
                    0 => Plane::Yz,
                    1 => Plane::Zx,
                    _ => Plane::Xy,
                },
                sign,
            });
            q = p.transpose() * q;
        }
        let f = Frame::from_pose(flange_offset);
        let qt = q.transpose();
        let (flange_r, flange_perm) = match exact_permutation(&f.r) {
            Some((p, r)) => {
                residue = residue.max(r);
                let fr = qt * p;
                (fr, SignedPermutation::of(&fr).map(|(p, _)| p))
            }
            None => (qt * f.r, None),
        };
        let shape = if out.len() == 6 {
            ChainShape::of(&out[1..], flange_perm.map_or(6, |p| flange_code(p.to)))
        } else {
            None
        };
        Some(ExactChain {
            joints: out,
            shape,
            flange_perm,
            flange: Frame {
                r: flange_r,
                p: qt * f.p,
            },
            residue,
        })
    }

    /// The flange frame from the last stored frame.
    #[inline]
    fn flange_of(&self, t: &Frame) -> Frame {
        Frame {
            r: match &self.flange_perm {
                Some(p) => p.right_of(&t.r),
                None => mul3(&t.r, &self.flange.r),
            },
            p: t.p + mul3v(&t.r, &self.flange.p),
        }
    }

    /// The frames after joint 1 (6-joint chain).
    #[inline(always)]
    fn frame1<L: Lanes>(&self, sc: &[(L, L); 6]) -> Frames<L> {
        let mut t = Frames::splat(&Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        });
        self.joints[0].advance_lanes(&mut t, sc[0].0, sc[0].1);
        t
    }

    /// Joints 2–6 and the flange of a 6-joint chain on a frame per lane, by the general
    /// loop ([`PlaneJoint::advance_lanes`]): what the compiled kernels compute, for any shape.
    #[inline(always)]
    fn tail_lanes<L: Lanes>(&self, frame1: &Frames<L>, sc: &[(L, L); 6]) -> Frames<L> {
        let mut t = *frame1;
        #[allow(clippy::needless_range_loop)] // k indexes the joints and their sines
        for k in 1..6 {
            self.joints[k].advance_lanes(&mut t, sc[k].0, sc[k].1);
        }
        self.flange_of_lanes(&t)
    }

    /// [`ExactChain::flange_of`] on a frame per lane for a flange whose [`flange_code`] is
    /// `F`: its permutation resolved at compile time (6, or no permutation: the dense product).
    #[inline(always)]
    fn flange_of_lanes_as<const F: u8, L: Lanes>(&self, t: &Frames<L>) -> Frames<L> {
        // Written out with inlined helpers (no array `map` or closures, which are not
        // always inlined, and then not compiled for the caller's instruction set).
        let m = &t.r;
        let r = match (F, &self.flange_perm) {
            (0..=5, Some(p)) => {
                let to = FLANGE_PERMUTATIONS[F as usize];
                [
                    scaled(&m[to[0]], p.sign[0]),
                    scaled(&m[to[1]], p.sign[1]),
                    scaled(&m[to[2]], p.sign[2]),
                ]
            }
            _ => {
                let b = &self.flange.r.data.0;
                [rotated(m, &b[0]), rotated(m, &b[1]), rotated(m, &b[2])]
            }
        };
        let fp = [self.flange.p.x, self.flange.p.y, self.flange.p.z];
        let o = rotated(m, &fp);
        Frames {
            r,
            p: [t.p[0] + o[0], t.p[1] + o[1], t.p[2] + o[2]],
        }
    }

    /// [`ExactChain::flange_of`] on a frame per lane: [`ExactChain::flange_of_lanes_as`] for
    /// this chain's flange, chosen at run time.
    #[inline(always)]
    fn flange_of_lanes<L: Lanes>(&self, t: &Frames<L>) -> Frames<L> {
        match self.flange_perm.map_or(6, |p| flange_code(p.to)) {
            0 => self.flange_of_lanes_as::<0, L>(t),
            1 => self.flange_of_lanes_as::<1, L>(t),
            2 => self.flange_of_lanes_as::<2, L>(t),
            3 => self.flange_of_lanes_as::<3, L>(t),
            4 => self.flange_of_lanes_as::<4, L>(t),
            5 => self.flange_of_lanes_as::<5, L>(t),
            _ => self.flange_of_lanes_as::<6, L>(t),
        }
    }

    /// Flange frame at `q` (`q.len()` = the joint count).
    fn fk(&self, q: &[f64]) -> Frame {
        let mut t = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        for (j, &v) in self.joints.iter().zip(q) {
            j.advance(&mut t, crate::trig::sin_cos(v));
        }
        self.flange_of(&t)
    }
}

/// One joint of the chain folded for [`RobotModel::fk_frame`]: the joint origin's rotation
/// times the joint rotation is `a + sin θ·b + (1 − cos θ)·c` (Rodrigues' formula with the
/// origin multiplied in: `a = R_o`, `b = R_o·K`, `c = R_o·K²`, `K` the axis' cross-product
/// matrix), the origin's translation is `p`, and a prismatic joint slides along `axis`
/// (its axis in the joint frame).
#[derive(Debug, Clone)]
pub(crate) struct FoldedJoint {
    a: Matrix3<f64>,
    b: Matrix3<f64>,
    c: Matrix3<f64>,
    p: Vector3<f64>,
    axis: Vector3<f64>,
    prismatic: bool,
}

/// The chain folded once at load time (see [`FoldedJoint`]), and the flange offset; and the
/// same chain with its structural zeros exact, when it has that form ([`ExactChain`]).
#[derive(Debug, Clone)]
pub(crate) struct FoldedChain {
    joints: Vec<FoldedJoint>,
    flange: Frame,
    pub(crate) exact: Option<ExactChain>,
}

impl FoldedChain {
    pub(crate) fn new(joints_in: &[crate::model::Joint], flange_offset: &Pose) -> FoldedChain {
        let joints = joints_in
            .iter()
            .map(|j| {
                let o = Frame::from_pose(&j.origin);
                let k = j.axis.into_inner().cross_matrix();
                FoldedJoint {
                    a: o.r,
                    b: o.r * k,
                    c: o.r * k * k,
                    p: o.p,
                    axis: j.axis.into_inner(),
                    prismatic: j.kind == JointKind::Prismatic,
                }
            })
            .collect();
        FoldedChain {
            joints,
            flange: Frame::from_pose(flange_offset),
            exact: ExactChain::new(joints_in, flange_offset),
        }
    }
}

impl FoldedJoint {
    /// Moves `t` (the parent body's frame) to this joint's frame, then through the joint:
    /// returns the joint frame before the motion (where its axis sits) and updates `t` to
    /// the child body's frame.
    #[inline]
    fn apply(&self, t: &mut Frame, v: f64) -> Frame {
        let at = Frame {
            r: mul3(&t.r, &self.a),
            p: t.p + mul3v(&t.r, &self.p),
        };
        if self.prismatic {
            t.p = at.p + mul3v(&at.r, &(self.axis * v));
            t.r = at.r;
        } else {
            // From the half angle, like the quaternion chain: 1 − cos θ = 2·sin²(θ/2) keeps
            // full relative precision for small angles.
            let (sh, ch) = crate::trig::sin_cos(0.5 * v);
            let s = 2.0 * sh * ch;
            let omc = 2.0 * sh * sh;
            let (a, b, c) = (&self.a, &self.b, &self.c);
            let local = Matrix3::new(
                a.m11 + s * b.m11 + omc * c.m11,
                a.m12 + s * b.m12 + omc * c.m12,
                a.m13 + s * b.m13 + omc * c.m13,
                a.m21 + s * b.m21 + omc * c.m21,
                a.m22 + s * b.m22 + omc * c.m22,
                a.m23 + s * b.m23 + omc * c.m23,
                a.m31 + s * b.m31 + omc * c.m31,
                a.m32 + s * b.m32 + omc * c.m32,
                a.m33 + s * b.m33 + omc * c.m33,
            );
            t.r = mul3(&t.r, &local);
            t.p = at.p;
        }
        at
    }
}

impl FoldedJoint {
    /// [`FoldedJoint::apply`] without the joint frame (what plain forward kinematics needs).
    #[inline]
    fn advance(&self, t: &mut Frame, v: f64) {
        t.p += mul3v(&t.r, &self.p);
        if self.prismatic {
            let r = mul3(&t.r, &self.a);
            t.p += mul3v(&r, &(self.axis * v));
            t.r = r;
        } else {
            let (sh, ch) = crate::trig::sin_cos(0.5 * v);
            let s = 2.0 * sh * ch;
            let omc = 2.0 * sh * sh;
            let (a, b, c) = (&self.a, &self.b, &self.c);
            let local = Matrix3::new(
                a.m11 + s * b.m11 + omc * c.m11,
                a.m12 + s * b.m12 + omc * c.m12,
                a.m13 + s * b.m13 + omc * c.m13,
                a.m21 + s * b.m21 + omc * c.m21,
                a.m22 + s * b.m22 + omc * c.m22,
                a.m23 + s * b.m23 + omc * c.m23,
                a.m31 + s * b.m31 + omc * c.m31,
                a.m32 + s * b.m32 + omc * c.m32,
                a.m33 + s * b.m33 + omc * c.m33,
            );
            t.r = mul3(&t.r, &local);
        }
    }
}

/// `a·b`, written out (nalgebra's generic product does not unroll as well here).
#[inline(always)]
pub(crate) fn mul3(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        a.m11 * b.m11 + a.m12 * b.m21 + a.m13 * b.m31,
        a.m11 * b.m12 + a.m12 * b.m22 + a.m13 * b.m32,
        a.m11 * b.m13 + a.m12 * b.m23 + a.m13 * b.m33,
        a.m21 * b.m11 + a.m22 * b.m21 + a.m23 * b.m31,
        a.m21 * b.m12 + a.m22 * b.m22 + a.m23 * b.m32,
        a.m21 * b.m13 + a.m22 * b.m23 + a.m23 * b.m33,
        a.m31 * b.m11 + a.m32 * b.m21 + a.m33 * b.m31,
        a.m31 * b.m12 + a.m32 * b.m22 + a.m33 * b.m32,
        a.m31 * b.m13 + a.m32 * b.m23 + a.m33 * b.m33,
    )
}

/// `a·v`, written out.
#[inline(always)]
pub(crate) fn mul3v(a: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a.m11 * v.x + a.m12 * v.y + a.m13 * v.z,
        a.m21 * v.x + a.m22 * v.y + a.m23 * v.z,
        a.m31 * v.x + a.m32 * v.y + a.m33 * v.z,
    )
}

impl RobotModel {
    /// Flange frame by forward kinematics of the folded chain: the same URDF chain as
    /// [`RobotModel::fk`], in matrix form (`q` must have `dof()` values).
    #[inline]
    pub(crate) fn fk_frame(&self, q: &[f64]) -> Frame {
        let mut t = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        for (j, &v) in self.folded.joints.iter().zip(q) {
            j.advance(&mut t, v);
        }
        let f = &self.folded.flange;
        Frame {
            r: mul3(&t.r, &f.r),
            p: t.p + mul3v(&t.r, &f.p),
        }
    }

    /// The flange frame for the closed-form IK re-check of a 6-joint chain, for a sequence
    /// of queries that share leading joint values (the branches of a closed-form solution
    /// share joint 1, the two wrist solutions of a spherical wrist joints 1–3): the partial
    /// products of the longest prefix equal (bit for bit) to the previous query's are
    /// reused, and each joint's sine and cosine are remembered ([`SharedFk::sin_cos`]).
    /// The chain is the [`ExactChain`] when the model has one (always for the shipped
    /// models), else the folded chain of [`RobotModel::fk_frame`].
    pub(crate) fn fk_recheck(&self, q: &[f64; 6], cache: &mut SharedFk) -> Frame {
        if self.folded.joints.len() != 6 {
            return self.fk_frame(q);
        }
        let mut l = 0;
        while l < cache.valid && q[l].to_bits() == cache.q[l].to_bits() {
            l += 1;
        }
        let mut t = cache.frames[l];
        match &self.folded.exact {
            Some(ex) => {
                // Only the first three frames are kept: consecutive branches share at most
                // their arm joints (1, or 1–3), and storing more costs more than it saves.
                #[allow(clippy::needless_range_loop)] // k indexes four arrays
                for k in l..6 {
                    let sc = cache.sin_cos(k, q[k]);
                    ex.joints[k].advance(&mut t, sc);
                    if k < 3 {
                        cache.frames[k + 1] = t;
                        cache.q[k] = q[k];
                    }
                }
                cache.valid = 3;
                ex.flange_of(&t)
            }
            None => {
                for (k, (joint, &v)) in self.folded.joints.iter().zip(q).enumerate().skip(l) {
                    joint.advance(&mut t, v);
                    cache.frames[k + 1] = t;
                    cache.q[k] = v;
                }
                cache.valid = 6;
                let f = &self.folded.flange;
                Frame {
                    r: mul3(&t.r, &f.r),
                    p: t.p + mul3v(&t.r, &f.p),
                }
            }
        }
    }

    /// [`RobotModel::fk_recheck`] of a 6-joint configuration per lane (four closed-form
    /// branches at once), by the [`ExactChain`], tested against `target` as
    /// [`Frame::within`] does (bit `i` for lane `i`); `None` when the model has no exact chain
    /// (the caller then re-checks lane by lane). `sc[k]` holds `trig::sin_cos(q[lane][k])`
    /// per lane, and `target` is the target in every lane. Each lane's flange frame is bit
    /// for bit the one [`RobotModel::fk_recheck`] computes: the same joints in the same
    /// order, the same operations per lane.
    #[inline(always)]
    pub(crate) fn fk_recheck_lanes<L: Lanes>(
        &self,
        sc: &[(L, L); 6],
        target: &Frames<L>,
        tol: &FrameTolerance,
    ) -> Option<u32> {
        Some(self.fk_lanes(sc, false)?.within(target, tol))
    }

    /// The flange frames of [`RobotModel::fk_recheck_lanes`]: by the chain's compiled kernel
    /// when its shape has one (what the re-check uses), or by the general loop if `general`
    /// (the tests hold both to the scalar chain).
    #[inline(always)]
    pub(crate) fn fk_lanes<L: Lanes>(&self, sc: &[(L, L); 6], general: bool) -> Option<Frames<L>> {
        let ex = self.exact6()?;
        let frame1 = ex.frame1(sc);
        Some(match ex.shape {
            Some(shape) if !general => shape.tail(ex, &frame1, sc),
            _ => ex.tail_lanes(&frame1, sc),
        })
    }

    /// The exact-structure chain, if the model has one with 6 joints.
    #[inline(always)]
    fn exact6(&self) -> Option<&ExactChain> {
        self.folded.exact.as_ref().filter(|ex| ex.joints.len() == 6)
    }

    /// Keeps the [`ExactChain`] only if it agrees with [`RobotModel::fk`] within 1e-12 m and
    /// 1e-12 rad on a fixed set of configurations (called once at load). The residues it
    /// sets to zero bound the difference far below that (see [`STRUCTURAL_ZERO`]); this is
    /// the check that the code computes the chain it is derived from.
    pub(crate) fn check_exact_chain(&mut self) {
        let Some(ex) = &self.folded.exact else {
            return;
        };
        let mut rng = crate::rng::SplitMix64::new(0xe8ac7);
        let agrees = (0..16).all(|i| {
            let q: Vec<f64> = (0..self.dof())
                .map(|_| if i == 0 { 0.0 } else { rng.range(-7.0, 7.0) })
                .collect();
            let (dp, da) = ex
                .fk(&q)
                .distance(&Frame::from_pose(&self.fk_unchecked(&q)));
            dp <= 1e-12 && da <= 1e-12
        });
        if !agrees || ex.residue > STRUCTURAL_ZERO {
            self.folded.exact = None;
        }
    }

    pub(crate) fn check_joints(&self, q: &[f64]) -> Result<(), KinError> {
        if q.len() != self.dof() {
            return Err(KinError::WrongJointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some(joint) = q.iter().position(|v| !v.is_finite()) {
            return Err(KinError::NonFinite { joint });
        }
        Ok(())
    }

    /// Pose of the flange in the base frame.
    pub fn fk(&self, q: &[f64]) -> Result<Pose, KinError> {
        self.check_joints(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// [`RobotModel::fk`] without the length check: `q` must have `dof()` values.
    #[inline]
    pub(crate) fn fk_unchecked(&self, q: &[f64]) -> Pose {
        let mut t = Pose::identity();
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.origin;
            apply_joint(&mut t, j.kind, &j.axis, v);
        }
        t * self.flange_offset
    }

    /// Poses of every body in the base frame: `[base, body moved by joint 1, …]`, then the
    /// flange last (`dof() + 2` poses).
    pub fn body_poses(&self, q: &[f64]) -> Result<Vec<Pose>, KinError> {
        self.check_joints(q)?;
        let mut out = Vec::with_capacity(self.dof() + 2);
        self.body_poses_into(q, &mut out);
        Ok(out)
    }

    pub(crate) fn body_poses_into(&self, q: &[f64], out: &mut Vec<Pose>) {
        out.clear();
        let mut t = Pose::identity();
        out.push(t);
        for (j, &v) in self.joints.iter().zip(q) {
            t *= j.origin;
            apply_joint(&mut t, j.kind, &j.axis, v);
            out.push(t);
        }
        out.push(t * self.flange_offset);
    }

    /// The geometric Jacobian at `q`: 6 × n, rows `[v; ω]` of the flange origin in the base
    /// frame (m/s and rad/s per rad/s of joint speed).
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinError> {
        self.check_joints(q)?;
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut j);
        Ok(j)
    }

    /// Fills `jac` (6 × n) and returns the flange frame, with one pass over the folded chain.
    pub(crate) fn jacobian_into(&self, q: &[f64], jac: &mut Matrix6xX<f64>) -> Frame {
        let mut t = Frame {
            r: Matrix3::identity(),
            p: Vector3::zeros(),
        };
        // First pass: store each joint's axis point and direction in the Jacobian's columns
        // (they are overwritten in the second pass, once the flange position is known).
        for (i, (j, &v)) in self.folded.joints.iter().zip(q).enumerate() {
            let at = j.apply(&mut t, v);
            let a = mul3v(&at.r, &j.axis);
            jac[(0, i)] = at.p.x;
            jac[(1, i)] = at.p.y;
            jac[(2, i)] = at.p.z;
            jac[(3, i)] = a.x;
            jac[(4, i)] = a.y;
            jac[(5, i)] = a.z;
        }
        let f = &self.folded.flange;
        let flange = Frame {
            r: mul3(&t.r, &f.r),
            p: t.p + mul3v(&t.r, &f.p),
        };
        let pe = flange.p;
        for (i, j) in self.folded.joints.iter().enumerate() {
            let p = Vector3::new(jac[(0, i)], jac[(1, i)], jac[(2, i)]);
            let a = Vector3::new(jac[(3, i)], jac[(4, i)], jac[(5, i)]);
            if j.prismatic {
                jac[(0, i)] = a.x;
                jac[(1, i)] = a.y;
                jac[(2, i)] = a.z;
                jac[(3, i)] = 0.0;
                jac[(4, i)] = 0.0;
                jac[(5, i)] = 0.0;
            } else {
                let lin = a.cross(&(pe - p));
                jac[(0, i)] = lin.x;
                jac[(1, i)] = lin.y;
                jac[(2, i)] = lin.z;
            }
        }
        flange
    }

    /// Yoshikawa's manipulability `sqrt(det(J·Jᵀ))` at `q` (0 at a singularity). The rows mix
    /// metres and radians, so the value is only comparable between configurations of the
    /// same robot; each model's metadata gives its own singularity threshold.
    pub fn manipulability(&self, q: &[f64]) -> Result<f64, KinError> {
        let j = self.jacobian(q)?;
        Ok(manipulability_of(&j))
    }
}

/// Yoshikawa's measure of a 6 × n Jacobian.
pub(crate) fn manipulability_of(j: &Matrix6xX<f64>) -> f64 {
    let jjt: Matrix6<f64> = j * j.transpose();
    jjt.determinant().max(0.0).sqrt()
}

#[inline]
fn apply_joint(t: &mut Pose, kind: JointKind, axis: &nalgebra::Unit<Vector3<f64>>, v: f64) {
    match kind {
        JointKind::Revolute => t.rotation *= axis_rotation(axis, v),
        JointKind::Prismatic => *t *= Translation3::from(axis.into_inner() * v),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::model::RobotModel;

    /// The shipped models' joint origins are quarter turns written as the double nearest
    /// π/2: every one has an exact-structure chain, whose residues are rounding noise, and
    /// which agrees with the URDF forward kinematics to rounding.
    #[test]
    fn shipped_models_have_an_exact_chain_that_agrees_with_the_urdf() {
        for name in crate::model::shipped_robot_names() {
            let m = RobotModel::shipped(name).unwrap();
            let ex = m.folded.exact.as_ref().unwrap_or_else(|| panic!("{name}"));
            assert!(ex.residue <= 4e-16, "{name}: residue {:e}", ex.residue);
            let mut rng = crate::rng::SplitMix64::new(31);
            let mut worst: (f64, f64) = (0.0, 0.0);
            for _ in 0..20_000 {
                let q: Vec<f64> = (0..m.dof()).map(|_| rng.range(-7.0, 7.0)).collect();
                let (dp, da) = ex
                    .fk(&q)
                    .distance(&super::Frame::from_pose(&m.fk(&q).unwrap()));
                worst = (worst.0.max(dp), worst.1.max(da));
            }
            assert!(worst.0 < 1e-14 && worst.1 < 1e-14, "{name}: {worst:?}");
        }
    }

    /// The re-check on lanes gives, per lane, the bits of the scalar one (the same frame, so
    /// the same answer to the tolerance test), whether the lanes share joint 1 or not, and
    /// whatever the tolerance.
    #[test]
    fn the_recheck_on_lanes_is_the_scalar_one_lane_by_lane() {
        recheck_on_lanes_is_scalar::<crate::lanes::F64x4>();
    }

    pub(crate) fn recheck_on_lanes_is_scalar<L: crate::lanes::Lanes>() {
        use super::{Frame, FrameTolerance, Frames, SharedFk};
        for name in ["ur5e", "abb_irb140"] {
            let m = RobotModel::shipped(name).unwrap();
            let mut rng = crate::rng::SplitMix64::new(77);
            let mut agree = [0usize; 2];
            for i in 0..20_000 {
                let mut q: [[f64; 6]; 4] =
                    std::array::from_fn(|_| std::array::from_fn(|_| rng.range(-7.0, 7.0)));
                // Joint 1 shared by the lanes now and then.
                if i % 2 == 0 {
                    for l in 1..4 {
                        q[l][0] = q[0][0];
                    }
                }
                let target = Frame::from_pose(&m.fk(&q[i % L::N]).unwrap());
                let tol = [
                    FrameTolerance::new(1e-9, 1e-9),
                    FrameTolerance::new(0.3, 0.5),
                    // Beyond a quarter turn the test takes the angle itself.
                    FrameTolerance::new(0.5, 1.0),
                ][i % 3]
                    .clone();
                let sc = std::array::from_fn(|k| {
                    (
                        L::from_fn(|l| crate::trig::sin_cos(q[l][k]).0),
                        L::from_fn(|l| crate::trig::sin_cos(q[l][k]).1),
                    )
                });
                let frames = m.fk_lanes(&sc, false).unwrap();
                let general = m.fk_lanes(&sc, true).unwrap();
                let within = frames.within(&Frames::splat(&target), &tol);
                for (l, ql) in q.iter().enumerate().take(L::N) {
                    let one = m.fk_recheck(ql, &mut SharedFk::new());
                    let lane = frames.lane_frame(l);
                    let bits = |f: &Frame| {
                        let mut v: Vec<u64> = f.r.iter().map(|x| x.to_bits()).collect();
                        v.extend(f.p.iter().map(|x| x.to_bits()));
                        v
                    };
                    assert_eq!(bits(&lane), bits(&one), "{name} {i} lane {l}");
                    assert_eq!(
                        bits(&general.lane_frame(l)),
                        bits(&one),
                        "{name} {i} lane {l}"
                    );
                    let ok = within & (1 << l) != 0;
                    assert_eq!(ok, one.within(&target, &tol), "{name} {i} lane {l}");
                    agree[ok as usize] += 1;
                }
            }
            // Both answers occur.
            assert!(agree[0] > 1000 && agree[1] > 1000, "{name}: {agree:?}");
        }
    }

    /// The shipped 6-axis robots' chains have compiled kernels (the speed of every
    /// closed-form query depends on it); the test above holds them to the general loop.
    #[test]
    fn the_shipped_six_axis_chains_have_compiled_kernels() {
        for name in ["ur5e", "abb_irb140"] {
            let m = RobotModel::shipped(name).unwrap();
            assert!(m.folded.exact.as_ref().unwrap().shape.is_some(), "{name}");
        }
    }

    /// A joint origin that is not a quarter turn has no exact-structure chain: the re-check
    /// then uses the folded chain, as before.
    #[test]
    fn a_general_joint_origin_keeps_the_folded_chain() {
        let urdf = r#"<robot name="tilted">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
            <origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
            <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#;
        let m = RobotModel::from_urdf_str(urdf).unwrap();
        assert!(m.folded.exact.is_none());
        // A quarter turn about a tilted axis is not a signed permutation either.
        let urdf = urdf
            .replace(r#"rpy="0.3 0 0""#, r#"rpy="0 0 0""#)
            .replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0.6 0.8"/>"#);
        let m = RobotModel::from_urdf_str(&urdf).unwrap();
        assert!(m.folded.exact.is_none());
    }
}
