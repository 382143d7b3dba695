//! The multibody model: the rear body (chassis) with six degrees of freedom,
//! the pivoting front axle as a revolute joint about the chassis x axis with
//! its oscillation stops, and the contact points of the wheels or tracks.
//!
//! Generalised velocities `u = [v, ω, φ̇]`: `v` the world velocity of the rear
//! body's CoG, `ω` the rear body's angular velocity in vehicle axes, `φ̇` the
//! rate of the front axle about the pivot axis (the 7th entry is locked at
//! zero when the front axle is rigid). The equations of motion are Kane's
//! `M(q) u̇ + b(q, u) = Q`, assembled from each body's Jacobian.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use overturn_model::{Body, ContactGroup, End, RunningGear, Side, Tractor, STANDARD_GRAVITY};

use super::contact::{PointProperties, ResolvedContacts, StopProperties};
use super::Rigid3dError;

/// 7×7 matrix of the generalised coordinates.
pub type Mat7 = SMatrix<f64, 7, 7>;
/// Generalised vector.
pub type Vec7 = SVector<f64, 7>;

/// Mass properties of one body in vehicle axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia {
    /// Mass, kg.
    pub mass: f64,
    /// CoG in vehicle axes (front axle at zero oscillation), m.
    pub cog: [f64; 3],
    /// Inertia tensor about the CoG, kg·m².
    pub inertia: [[f64; 3]; 3],
}

/// The pivoting front axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontAxleJoint {
    /// A point of the pivot axis (vehicle axes), m.
    pub pivot: Vector3<f64>,
    /// Oscillation limit each way, rad.
    pub limit: f64,
    /// Stop properties.
    pub stop: StopProperties,
    /// Front body mass, kg.
    pub mass: f64,
    /// Front body CoG (vehicle axes, φ = 0), m.
    pub cog: Vector3<f64>,
    /// Front body inertia about its CoG (vehicle axes, φ = 0), kg·m².
    pub inertia: Matrix3<f64>,
}

/// The front body's kinematics at one axle angle (vehicle axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrontState {
    /// Rotation of the front body about the pivot axis.
    pub rx: Matrix3<f64>,
    /// Front CoG from the pivot, m.
    pub rho_p: Vector3<f64>,
    /// Front CoG from the rear CoG, m.
    pub rho: Vector3<f64>,
    /// Front body inertia about its CoG, turned with the axle, kg·m².
    pub inertia: Matrix3<f64>,
    /// Front body mass, kg.
    pub mass: f64,
}

/// What drives the tangential velocity of a contact's rim or belt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelDrive {
    /// The wheel or track cannot turn (brakes on): rim speed zero.
    Braked,
    /// The wheel rolls freely: no longitudinal force.
    FreeRolling,
    /// Rim or belt speed from drive channel `n` of the inputs.
    Channel(usize),
}

/// Geometry of a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactShape {
    /// A thin disk (wheel) in its centre plane: the contact is the lowest
    /// point of the disk; centre in vehicle axes at φ = 0.
    Wheel {
        /// Wheel centre, m.
        centre: Vector3<f64>,
        /// Unloaded radius, m.
        radius: f64,
        /// Index of its steer angle in the inputs, if steered.
        steer: Option<usize>,
    },
    /// A point of a track's ground run, fixed in vehicle axes (z = 0); the
    /// belt moves through it.
    TrackPoint {
        /// Position, m.
        position: Vector3<f64>,
    },
}

/// One contact point of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPoint {
    /// Label, e.g. `rear-left` or `left-track-outer-3`.
    pub label: String,
    /// Group: a wheel or a whole track (index into [`Model::groups`]).
    pub group: usize,
    /// The body that carries it.
    pub body: Body,
    /// Side of the tractor.
    pub side: Side,
    /// Rear or front end (tracks: the nearer end).
    pub end: End,
    /// Geometry.
    pub shape: ContactShape,
    /// Stiffness, damping, friction.
    pub props: PointProperties,
    /// Drive of its rim or belt.
    pub drive: WheelDrive,
}

/// The assembled model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Rear body (whole tractor when the front axle is rigid).
    pub rear_mass: f64,
    /// Rear body CoG in vehicle axes, m.
    pub rear_cog: Vector3<f64>,
    /// Rear body inertia about its CoG, kg·m².
    pub rear_inertia: Matrix3<f64>,
    /// Pivoting front axle, if any.
    pub front: Option<FrontAxleJoint>,
    /// Contact points.
    pub contacts: Vec<ContactPoint>,
    /// Contact groups (the tractor's, [`Tractor::contact_groups`]).
    pub groups: Vec<ContactGroup>,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Track width used for scales (narrowest track or gauge), m.
    pub width: f64,
    /// Base length (wheelbase or track contact length), m.
    pub length: f64,
    /// Modelling assumptions, in words.
    pub assumptions: Vec<String>,
}

impl Model {
    /// Build the model of a validated tractor with resolved contact properties.
    pub fn new(t: &Tractor, c: &ResolvedContacts) -> Result<Model, Rigid3dError> {
        // The tractor's own assumptions already say where the inertia came from.
        let mut assumptions = Vec::new();
        let mut contacts = Vec::new();
        let (width, length) = match t.gear {
            RunningGear::Wheeled(w) => (w.front_track.min(w.rear_track), w.wheelbase),
            RunningGear::Tracked(tr) => (tr.gauge, tr.contact_length),
        };
        let mut front = None;
        let (mut rear_mass, mut rear_cog, mut rear_inertia) = (t.mass, t.cog, t.inertia);
        if let Some(a) = t.front_axle {
            let stop = c
                .stop
                .ok_or_else(|| Rigid3dError::invalid("front_axle", "(stop)", "stop properties missing"))?;
            // The split of the tractor's inertia between the two bodies is the model crate's.
            let fb = t.front_body();
            let fi = fb.inertia;
            let (rb, split_ok) = t.rear_body_with_flag();
            rear_inertia = rb.inertia;
            if !split_ok {
                assumptions.push(
                    "the tractor's inertia minus the front body's is not positive definite: the rear body takes the whole tractor's inertia".into(),
                );
            }
            assumptions.push(format!(
                "front body inertia estimated from two wheels and an axle beam: Ixx {:.4e}, Iyy {:.4e}, Izz {:.4e} kg·m²; rear body inertia is the tractor's less the front body's",
                fi[(0, 0)],
                fi[(1, 1)],
                fi[(2, 2)]
            ));
            rear_mass = rb.mass;
            rear_cog = rb.cog;
            front = Some(FrontAxleJoint {
                pivot: a.pivot,
                limit: a.limit,
                stop,
                mass: a.mass,
                cog: a.cog,
                inertia: fi,
            });
        }
        match t.gear {
            RunningGear::Wheeled(_) => {
                let fp = c
                    .front_tyre
                    .ok_or_else(|| Rigid3dError::invalid("wheels.front_tyre", "(contact)", "properties missing"))?;
                let rp = c
                    .rear_tyre
                    .ok_or_else(|| Rigid3dError::invalid("wheels.rear_tyre", "(contact)", "properties missing"))?;
                for (i, corner) in t.corners().into_iter().flatten().enumerate() {
                    let props = match corner.end {
                        End::Rear => rp,
                        End::Front => fp,
                    };
                    contacts.push(ContactPoint {
                        label: corner.label().into(),
                        group: i,
                        body: corner.body,
                        side: corner.side,
                        end: corner.end,
                        shape: ContactShape::Wheel {
                            centre: corner.centre(),
                            radius: corner.tyre.radius,
                            // The steer angles are right, left.
                            steer: match corner.end {
                                End::Front => Some(match corner.side {
                                    Side::Right => 0,
                                    Side::Left => 1,
                                }),
                                End::Rear => None,
                            },
                        },
                        props,
                        drive: WheelDrive::Braked,
                    });
                }
            }
            RunningGear::Tracked(_) => {
                let p = c
                    .track_point
                    .ok_or_else(|| Rigid3dError::invalid("tracks", "(contact)", "properties missing"))?;
                let n = c.track_points_per_row;
                let rows: Vec<_> = t.track_rows().into_iter().flatten().collect();
                for (g, side) in Side::BOTH.into_iter().enumerate() {
                    for row in rows.iter().filter(|r| r.side == side) {
                        for k in 0..n {
                            contacts.push(ContactPoint {
                                label: row.point_label(k),
                                group: g,
                                body: Body::Rear,
                                side,
                                end: if 2 * k < n { End::Rear } else { End::Front },
                                shape: ContactShape::TrackPoint {
                                    position: row.point(k, n),
                                },
                                props: p,
                                drive: WheelDrive::Braked,
                            });
                        }
                    }
                }
                assumptions.push(
                    "tracks: rigid ground run (no sag between rollers), belt inertia neglected; each contact point's belt speed is the track speed".into(),
                );
            }
        }
        if t.wheels().is_some() {
            assumptions.push(
                "wheels: thin disks in their centre planes, rim speed prescribed (wheel spin inertia neglected)".into(),
            );
        }
        let model = Model {
            rear_mass,
            rear_cog,
            rear_inertia,
            front,
            contacts,
            groups: t.contact_groups(),
            gravity: STANDARD_GRAVITY,
            width,
            length,
            assumptions,
        };
        Ok(model)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.rear_mass + self.front.map(|f| f.mass).unwrap_or(0.0)
    }

    /// Mass properties of the bodies for outputs.
    pub fn bodies(&self) -> Vec<(String, BodyInertia)> {
        let conv = |m: &Matrix3<f64>| {
            let mut o = [[0.0; 3]; 3];
            for (i, row) in o.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = m[(i, j)];
                }
            }
            o
        };
        let mut out = vec![(
            if self.front.is_some() { "rear body" } else { "tractor" }.to_string(),
            BodyInertia {
                mass: self.rear_mass,
                cog: self.rear_cog.into(),
                inertia: conv(&self.rear_inertia),
            },
        )];
        if let Some(f) = &self.front {
            out.push((
                "front body".into(),
                BodyInertia {
                    mass: f.mass,
                    cog: f.cog.into(),
                    inertia: conv(&f.inertia),
                },
            ));
        }
        out
    }

    /// Rotation of the front body about the pivot axis (vehicle axes).
    #[inline]
    pub(crate) fn front_rotation(phi: f64) -> Matrix3<f64> {
        Self::front_rotation_at(phi, Self::axle_sin_cos(phi))
    }

    /// [`Model::front_rotation`] with the angle's `(sin, cos)` given
    /// ([`Model::axle_sin_cos`]).
    #[inline]
    pub(crate) fn front_rotation_at(phi: f64, (s, c): (f64, f64)) -> Matrix3<f64> {
        if phi == 0.0 {
            return Matrix3::identity();
        }
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }

    /// The front body's kinematics at the axle angle `phi` (`None` without a
    /// pivoting axle): computed once per step and shared by the mass matrix,
    /// gravity, the potential energy and the contact geometry.
    #[inline]
    pub(crate) fn front_state(&self, phi: f64) -> Option<FrontState> {
        self.front.as_ref().map(|f| {
            let (s, c) = Self::axle_sin_cos(phi);
            let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
            let rho_p = rx * (f.cog - f.pivot);
            // rx·I·rxᵀ for a turn about x: the x row and column turn as vectors,
            // the yz block as a 2×2 tensor (a third of the general product).
            let i = &f.inertia;
            let (yy, yz, zz) = (i[(1, 1)], 0.5 * (i[(1, 2)] + i[(2, 1)]), i[(2, 2)]);
            let (xy, xz) = (c * i[(0, 1)] - s * i[(0, 2)], s * i[(0, 1)] + c * i[(0, 2)]);
            let (c2, s2, cs) = (c * c, s * s, c * s);
            let nyy = c2 * yy - 2.0 * cs * yz + s2 * zz;
            let nzz = s2 * yy + 2.0 * cs * yz + c2 * zz;
            let nyz = cs * (yy - zz) + (c2 - s2) * yz;
            let inertia = Matrix3::new(i[(0, 0)], xy, xz, xy, nyy, nyz, xz, nyz, nzz);
            FrontState {
                rx,
                rho_p,
                rho: (f.pivot - self.rear_cog) + rho_p,
                inertia,
                mass: f.mass,
            }
        })
    }

    /// Mass matrix and velocity-product (bias) vector at the configuration
    /// `(rot, phi)` and velocities `u`.
    pub(crate) fn mass_and_bias(&self, rot: &Matrix3<f64>, phi: f64, u: &Vec7) -> (Mat7, Vec7) {
        self.mass_and_bias_with(rot, self.front_state(phi).as_ref(), u)
    }

    /// [`Model::mass_and_bias`] with the front kinematics given. Closed form of
    /// `m_f·AᵀA + BᵀI_f·B` (A, B: the Jacobians of the front CoG's velocity and
    /// of the front body's angular velocity), about a fifth of the work of the
    /// 3×7 products.
    pub(crate) fn mass_and_bias_with(&self, rot: &Matrix3<f64>, front: Option<&FrontState>, u: &Vec7) -> (Mat7, Vec7) {
        let mut m = Mat7::zeros();
        let mut b = Vec7::zeros();
        let w = Vector3::new(u[3], u[4], u[5]);
        for i in 0..3 {
            m[(i, i)] = self.rear_mass;
        }
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rear_inertia);
        let gyro = w.cross(&(self.rear_inertia * w));
        b[3] += gyro.x;
        b[4] += gyro.y;
        b[5] += gyro.z;
        match front {
            None => {
                m[(6, 6)] = 1.0;
            }
            Some(f) => {
                let mf = f.mass;
                let (rho, rho_p, inertia) = (&f.rho, &f.rho_p, &f.inertia);
                // e = x̂ × ρ_p: the front CoG's velocity per unit axle rate (vehicle axes).
                let e = Vector3::new(0.0, -rho_p.z, rho_p.y);
                let rc = rot * rho.cross_matrix();
                let re = rot * e;
                for i in 0..3 {
                    m[(i, i)] += mf;
                    for j in 0..3 {
                        m[(i, 3 + j)] -= mf * rc[(i, j)];
                        m[(3 + j, i)] -= mf * rc[(i, j)];
                    }
                    m[(i, 6)] += mf * re[i];
                    m[(6, i)] += mf * re[i];
                }
                let rr = rho.norm_squared();
                let ie = inertia.column(0);
                let re6 = rho.cross(&e) * mf + ie;
                for i in 0..3 {
                    for j in 0..3 {
                        let d = if i == j { rr } else { 0.0 };
                        m[(3 + i, 3 + j)] += mf * (d - rho[i] * rho[j]) + inertia[(i, j)];
                    }
                    m[(3 + i, 6)] += re6[i];
                    m[(6, 3 + i)] += re6[i];
                }
                m[(6, 6)] += mf * e.norm_squared() + inertia[(0, 0)];
                // Bias accelerations.
                let phid = u[6];
                let spin = Vector3::new(phid, 0.0, 0.0);
                let sp = spin.cross(rho_p);
                let wv = w.cross(rho) + sp;
                let lin = w.cross(&sp) + spin.cross(&sp) + w.cross(&wv);
                let omega_f = w + spin;
                let ang = w.cross(&spin);
                let rot_b = inertia * ang + omega_f.cross(&(inertia * omega_f));
                let lw = rot * lin * mf;
                let lm = rho.cross(&lin) * mf + rot_b;
                b[0] += lw.x;
                b[1] += lw.y;
                b[2] += lw.z;
                b[3] += lm.x;
                b[4] += lm.y;
                b[5] += lm.z;
                b[6] += mf * e.dot(&lin) + rot_b.x;
            }
        }
        (m, b)
    }

    /// World position of the front body's CoG and of the rear body's, given
    /// the rear CoG position `r`.
    pub(crate) fn cog_positions(
        &self,
        r: &Vector3<f64>,
        rot: &Matrix3<f64>,
        phi: f64,
    ) -> (Vector3<f64>, Option<Vector3<f64>>) {
        let front = self.front.as_ref().map(|f| {
            let rx = Self::front_rotation(phi);
            r + rot * ((f.pivot - self.rear_cog) + rx * (f.cog - f.pivot))
        });
        (*r, front)
    }

    /// System CoG in world axes.
    pub fn system_cog(&self, r: &Vector3<f64>, rot: &Matrix3<f64>, phi: f64) -> Vector3<f64> {
        let (rc, fc) = self.cog_positions(r, rot, phi);
        match (fc, &self.front) {
            (Some(fc), Some(f)) => (rc * self.rear_mass + fc * f.mass) / self.total_mass(),
            _ => rc,
        }
    }

    /// Generalised gravity force.
    pub(crate) fn gravity_force(&self, rot: &Matrix3<f64>, phi: f64) -> Vec7 {
        self.gravity_force_with(rot, self.front_state(phi).as_ref())
    }

    /// [`Model::gravity_force`] with the front kinematics given.
    pub(crate) fn gravity_force_with(&self, rot: &Matrix3<f64>, front: Option<&FrontState>) -> Vec7 {
        let mut q = Vec7::zeros();
        q[2] = -self.gravity * self.rear_mass;
        if let Some(f) = front {
            let ff = Vector3::new(0.0, 0.0, -self.gravity * f.mass);
            add_point_force(&mut q, rot, &f.rho, Some(&f.rho_p), &ff);
        }
        q
    }

    /// `(sin φ, cos φ)` of the axle angle, `(0, 1)` at zero, as
    /// [`Model::front_state`] takes them.
    #[inline]
    pub(crate) fn axle_sin_cos(phi: f64) -> (f64, f64) {
        if phi == 0.0 {
            (0.0, 1.0)
        } else {
            phi.sin_cos()
        }
    }

    /// Potential energy of gravity, J (zero at z = 0), from the axle angle's `(sin, cos)`: the
    /// front CoG as [`Model::front_state`] computes it, without the rest of
    /// the front kinematics (the quasi-static bookings need the energy alone).
    pub(crate) fn potential_energy_at(&self, r: &Vector3<f64>, rot: &Matrix3<f64>, (s, c): (f64, f64)) -> f64 {
        let mut e = self.rear_mass * self.gravity * r.z;
        if let Some(f) = &self.front {
            let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
            let rho = (f.pivot - self.rear_cog) + rx * (f.cog - f.pivot);
            e += f.mass * self.gravity * (r.z + rot.row(2).dot(&rho.transpose()));
        }
        e
    }

    /// [`Model::potential_energy_at`] with the front kinematics given.
    pub(crate) fn potential_energy_with(
        &self,
        r: &Vector3<f64>,
        rot: &Matrix3<f64>,
        front: Option<&FrontState>,
    ) -> f64 {
        let mut e = self.rear_mass * self.gravity * r.z;
        if let Some(f) = front {
            e += f.mass * self.gravity * (r.z + rot.row(2).dot(&f.rho.transpose()));
        }
        e
    }
}

/// Add the generalised force of a world force `f` at a point with lever arm
/// `rho` from the rear CoG and `sigma` from the pivot (front body points), both
/// in vehicle axes.
#[inline]
pub(crate) fn add_point_force(
    q: &mut Vec7,
    rot: &Matrix3<f64>,
    rho: &Vector3<f64>,
    sigma: Option<&Vector3<f64>>,
    f: &Vector3<f64>,
) {
    q[0] += f.x;
    q[1] += f.y;
    q[2] += f.z;
    let fb = rot.transpose() * f;
    let m = rho.cross(&fb);
    q[3] += m.x;
    q[4] += m.y;
    q[5] += m.z;
    if let Some(s) = sigma {
        q[6] += s.y * fb.z - s.z * fb.y;
    }
}

/// World velocity of a point with lever arms `rho`, `sigma` (vehicle axes).
#[inline]
pub(crate) fn point_velocity(
    u: &Vec7,
    rot: &Matrix3<f64>,
    rho: &Vector3<f64>,
    sigma: Option<&Vector3<f64>>,
) -> Vector3<f64> {
    let w = Vector3::new(u[3], u[4], u[5]);
    let mut rel = w.cross(rho);
    if let Some(s) = sigma {
        rel += Vector3::new(u[6], 0.0, 0.0).cross(s);
    }
    Vector3::new(u[0], u[1], u[2]) + rot * rel
}

/// The generalised vector `g` of a world direction `a` at a point with lever
/// arms `rho`, `sigma` (vehicle axes): `a·v_point = g·u`, and a force `f·a`
/// at the point has the generalised force `f·g`.
#[inline]
pub(crate) fn direction_jacobian(
    a: &Vector3<f64>,
    rot: &Matrix3<f64>,
    rho: &Vector3<f64>,
    sigma: Option<&Vector3<f64>>,
) -> Vec7 {
    let ab = rot.transpose() * a;
    let m = rho.cross(&ab);
    let s6 = sigma.map(|s| s.y * ab.z - s.z * ab.y).unwrap_or(0.0);
    Vec7::from([a.x, a.y, a.z, m.x, m.y, m.z, s6])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mass matrix and bias as the products of the front body's Jacobians
    /// (the straightforward form the closed form replaces).
    fn mass_and_bias_products(model: &Model, rot: &Matrix3<f64>, phi: f64, u: &Vec7) -> (Mat7, Vec7) {
        let mut m = Mat7::zeros();
        let mut b = Vec7::zeros();
        let w = Vector3::new(u[3], u[4], u[5]);
        for i in 0..3 {
            m[(i, i)] = model.rear_mass;
        }
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&model.rear_inertia);
        let gyro = w.cross(&(model.rear_inertia * w));
        b[3] += gyro.x;
        b[4] += gyro.y;
        b[5] += gyro.z;
        let f = model.front.as_ref().unwrap();
        let rx = Model::front_rotation(phi);
        let ex = Vector3::x();
        let rho_p = rx * (f.cog - f.pivot);
        let rho = (f.pivot - model.rear_cog) + rho_p;
        let phid = u[6];
        let mut a = SMatrix::<f64, 3, 7>::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-rot * rho.cross_matrix()));
        a.fixed_view_mut::<3, 1>(0, 6).copy_from(&(rot * ex.cross(&rho_p)));
        let mut bm = SMatrix::<f64, 3, 7>::zeros();
        bm.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
        bm[(0, 6)] = 1.0;
        let inertia = rx * f.inertia * rx.transpose();
        m += a.transpose() * a * f.mass + bm.transpose() * inertia * bm;
        let spin = ex * phid;
        let wv = w.cross(&rho) + spin.cross(&rho_p);
        let lin = w.cross(&spin.cross(&rho_p)) + spin.cross(&spin.cross(&rho_p)) + w.cross(&wv);
        let omega_f = w + spin;
        let ang = w.cross(&spin);
        b += a.transpose() * (rot * lin) * f.mass
            + bm.transpose() * (inertia * ang + omega_f.cross(&(inertia * omega_f)));
        (m, b)
    }

    #[test]
    fn closed_form_mass_matrix_matches_the_jacobian_products() {
        let text = include_str!("../../../examples/reference_4wd.toml");
        let t = Tractor::from_toml_str(text, "reference_4wd.toml").unwrap();
        let c = super::super::contact::resolve(&t, &super::super::ContactModel::no_sideslip()).unwrap();
        let model = Model::new(&t, &c).unwrap();
        let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        let u = Vec7::from([0.3, -0.2, 0.1, 0.7, -0.4, 0.25, 1.3]);
        let (m0, b0) = mass_and_bias_products(&model, &rot, 0.12, &u);
        let (m1, b1) = model.mass_and_bias(&rot, 0.12, &u);
        // 1e-12: round-off of sums of terms of order 1e4.
        assert!((m0 - m1).abs().max() < 1e-12 * m0.abs().max(), "{}", m0 - m1);
        assert!((b0 - b1).abs().max() < 1e-12 * b0.abs().max(), "{}", b0 - b1);
        let fs = model.front_state(0.12).unwrap();
        let rx = Model::front_rotation(0.12);
        let f = model.front.as_ref().unwrap();
        let mut skew = f.inertia;
        skew[(1, 2)] += 3.0;
        skew[(2, 1)] += 3.0;
        skew[(0, 2)] += 2.0;
        skew[(2, 0)] += 2.0;
        let mut m2 = model.clone();
        m2.front.as_mut().unwrap().inertia = skew;
        let turned = m2.front_state(0.12).unwrap().inertia;
        // 1e-12: round-off of the turned tensor (entries of order 1e2).
        assert!((turned - rx * skew * rx.transpose()).abs().max() < 1e-12 * skew.abs().max());
        assert!((fs.inertia - rx * f.inertia * rx.transpose()).abs().max() < 1e-12 * f.inertia.abs().max());
        let r = Vector3::new(0.1, 0.2, 0.9);
        let (_, fc) = model.cog_positions(&r, &rot, 0.12);
        let pe = model.rear_mass * model.gravity * r.z + fs.mass * model.gravity * fc.unwrap().z;
        assert!((pe - model.potential_energy_at(&r, &rot, Model::axle_sin_cos(0.12))).abs() < 1e-9);
    }
}
