//! Spatial inertias `[[A, H], [H^T, M]]` about a frame origin: a rigid link's (Featherstone
//! Eq. 2.63) in the lane layout of the articulated inertias, and the plain layout that the
//! rotation by a general twist works in.

use super::Sym3;
use crate::params::LinkInertia;
use crate::simd::Pair;
use crate::Mat3;

/// Spatial inertia `[[A, H], [H^T, M]]` about the frame origin (kg m^2, kg m, kg), entry by
/// entry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inertia {
    pub a: Sym3,
    pub h: Mat3,
    pub m: Sym3,
}

/// A link's rigid spatial inertia in its own frame (Featherstone Eq. 2.63) as
/// [`super::ArticulatedInertia::add_rigid`] adds it: `(A_jk, M_jk)` with
/// `A = I_c + m (|c|^2 1 - c c^T)`, `M = m 1`, and `H = [m c]x` in the layout of
/// [`super::ArticulatedInertia`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigidInertia {
    pub(super) am: [Pair; 6],
    pub(super) hc: [Pair; 3],
    pub(super) h2: [f64; 3],
}

impl RigidInertia {
    /// Of a link's mass m, centre of mass c and inertia I_c about c, in its own frame.
    pub fn new(l: &LinkInertia) -> RigidInertia {
        let (m, c) = (l.mass, l.com);
        let mc = c * m;
        let ic = &l.inertia_com;
        // A = I_c + m (|c|^2 1 - c c^T), entry by entry.
        let a = Sym3 {
            xx: ic[(0, 0)] + mc.y * c.y + mc.z * c.z,
            yy: ic[(1, 1)] + mc.x * c.x + mc.z * c.z,
            zz: ic[(2, 2)] + mc.x * c.x + mc.y * c.y,
            xy: ic[(0, 1)] - mc.x * c.y,
            xz: ic[(0, 2)] - mc.x * c.z,
            yz: ic[(1, 2)] - mc.y * c.z,
        };
        let p = Pair::new;
        RigidInertia {
            am: [p(a.xx, m), p(a.yy, m), p(a.zz, m), p(a.xy, 0.0), p(a.xz, 0.0), p(a.yz, 0.0)],
            hc: [p(0.0, mc.z), p(-mc.z, 0.0), p(mc.y, -mc.x)],
            h2: [-mc.y, mc.x, 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::m6;
    use super::super::ArticulatedInertia;
    use super::*;
    use crate::dynamics::reference::spatial::rigid_inertia;

    /// Added to a zero inertia, a link's rigid inertia is the textbook one of the reference.
    #[test]
    fn rigid_inertia_is_the_reference_one() {
        let mut links = crate::params::paper_links().to_vec();
        links.push(LinkInertia {
            mass: 3.0,
            com: crate::Vec3::new(0.1, -0.4, 0.25),
            inertia_com: Mat3::new(0.5, 0.01, 0.02, 0.01, 0.6, 0.03, 0.02, 0.03, 0.7),
        });
        for l in links {
            let mut i = ArticulatedInertia::default();
            i.add_rigid(&RigidInertia::new(&l));
            let want = rigid_inertia::<f64>(&l);
            assert!((m6(&i.to_inertia()) - want).abs().max() < 1e-15 * want.abs().max());
        }
    }
}
