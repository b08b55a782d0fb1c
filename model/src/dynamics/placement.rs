//! World-frame placement of every link at one configuration: rotation R_0i, origin o_i, joint
//! axis z_i, centre of mass c_i and the CoM inertia tensor in world axes. It is the "Data"
//! shared by the recursive algorithms (RNEA, CRBA, Coriolis matrix, energies), computed with
//! rotation matrices directly from the modified D-H rows (no quaternions), on the stack.

use crate::{Mat3, Model, Vec3, Vec7, N};

/// Link placements in frame {0}.
#[derive(Debug, Clone, Copy)]
pub struct Placements {
    /// R_0i (index i-1 for frame {i}).
    pub rot: [Mat3; N],
    /// Origin o_i of frame {i} (m).
    pub origin: [Vec3; N],
    /// Joint axis z_i (unit), the third column of R_0i.
    pub axis: [Vec3; N],
    /// Centre of mass c_i (m).
    pub com: [Vec3; N],
    /// Inertia tensor about c_i in world axes, R_0i I_c R_0i^T (kg m^2).
    pub inertia: [Mat3; N],
}

/// sin and cos of a D-H twist, exact for the common multiples of 90 deg.
#[inline]
fn twist_sin_cos(alpha: f64) -> (f64, f64) {
    const H: f64 = core::f64::consts::FRAC_PI_2;
    if alpha == 0.0 {
        (0.0, 1.0)
    } else if alpha == H {
        (1.0, 0.0)
    } else if alpha == -H {
        (-1.0, 0.0)
    } else {
        alpha.sin_cos()
    }
}

impl Placements {
    /// Forward kinematics `T(i-1,i) = RotX(alpha) TransX(a) RotZ(q) TransZ(d)` (Sec. 2.1).
    pub fn new(model: &Model, q: &Vec7) -> Self {
        let mut rot = [Mat3::identity(); N];
        let mut origin = [Vec3::zeros(); N];
        let mut axis = [Vec3::zeros(); N];
        let mut com = [Vec3::zeros(); N];
        let mut inertia = [Mat3::zeros(); N];
        let mut r = Mat3::identity();
        let mut o = Vec3::zeros();
        for i in 0..N {
            let row = &model.dh[i];
            let (sa, ca) = twist_sin_cos(row.alpha_prev);
            let (sq, cq) = q[i].sin_cos();
            let x = r.column(0).into_owned();
            let y = r.column(1).into_owned();
            let z = r.column(2).into_owned();
            // R RotX(alpha): columns x, ca y + sa z, -sa y + ca z.
            let y1 = y * ca + z * sa;
            let z1 = z * ca - y * sa;
            // ... RotZ(q): columns cq x + sq y1, -sq x + cq y1, z1.
            let xn = x * cq + y1 * sq;
            let yn = y1 * cq - x * sq;
            o += x * row.a_prev + z1 * row.d;
            r = Mat3::from_columns(&[xn, yn, z1]);
            let l = &model.links[i];
            rot[i] = r;
            origin[i] = o;
            axis[i] = z1;
            com[i] = o + r * l.com;
            inertia[i] = r * l.inertia_com * r.transpose();
        }
        Placements {
            rot,
            origin,
            axis,
            com,
            inertia,
        }
    }
}
