//! The oscillating upper rivulet, one angle per element (paper Eqs. 2-4).
//!
//! `theta_i'' + 2 zeta_r omega_r |theta_i'|^alpha_r theta_i' + omega_r^2 theta_i
//!   = sin(theta0 + theta_i) a_i / R`,
//! where `a_i` is the element-midpoint cable acceleration, the mean of the two
//! adjacent nodal accelerations (supports at rest): exactly the `Mr` matrix of Eq. 4.

/// The damping law `2 zeta_r omega_r |theta'|^alpha_r`, with fast paths for the
/// viscous (`alpha_r = 0`) and fluid (`alpha_r = 1`) cases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DampingLaw {
    /// `alpha_r = 0`.
    Viscous,
    /// `alpha_r = 1`.
    Fluid,
    /// Any other `alpha_r >= 0`.
    Power(f64),
}

/// Constants of the rivulet equation for one model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rivulet {
    /// `omega_r` \[rad/s\].
    pub omega: f64,
    /// `zeta_r` \[-\].
    pub damping_ratio: f64,
    /// `alpha_r` \[-\].
    pub damping_exponent: f64,
    /// `R` \[m\], cable radius.
    pub radius: f64,
    /// `theta0` \[rad\], equilibrium angle at the model's wind speed.
    pub theta0: f64,
    law: DampingLaw,
    /// `2 zeta_r omega_r`.
    two_zeta_omega: f64,
}

impl Rivulet {
    /// Rivulet constants (`omega` \[rad/s\], `radius` \[m\], `theta0` \[rad\]).
    pub fn new(
        omega: f64,
        damping_ratio: f64,
        damping_exponent: f64,
        radius: f64,
        theta0: f64,
    ) -> Self {
        let law = if damping_exponent == 0.0 {
            DampingLaw::Viscous
        } else if damping_exponent == 1.0 {
            DampingLaw::Fluid
        } else {
            DampingLaw::Power(damping_exponent)
        };
        Rivulet {
            omega,
            damping_ratio,
            damping_exponent,
            radius,
            theta0,
            law,
            two_zeta_omega: 2.0 * damping_ratio * omega,
        }
    }

    /// The nonlinear damping term `2 zeta_r omega_r |theta'|^alpha_r theta'` \[rad/s^2\].
    #[inline]
    pub fn damping_force(&self, theta_dot: f64) -> f64 {
        let g = match self.law {
            DampingLaw::Viscous => 1.0,
            DampingLaw::Fluid => theta_dot.abs(),
            DampingLaw::Power(a) => theta_dot.abs().powf(a),
        };
        self.two_zeta_omega * g * theta_dot
    }

    /// `theta''` \[rad/s^2\] from the rivulet state and the element-midpoint cable
    /// acceleration `a_mid` \[m/s^2\] (Eq. 3).
    /// `d/dtheta'` of [`Rivulet::damping_force`] \[1/s\]:
    /// `2 zeta_r omega_r (alpha_r + 1) |theta'|^alpha_r`.
    #[inline]
    pub fn damping_derivative(&self, theta_dot: f64) -> f64 {
        let g = match self.law {
            DampingLaw::Viscous => 1.0,
            DampingLaw::Fluid => 2.0 * theta_dot.abs(),
            DampingLaw::Power(a) => (a + 1.0) * theta_dot.abs().powf(a),
        };
        self.two_zeta_omega * g
    }

    #[inline]
    pub fn acceleration(&self, theta: f64, theta_dot: f64, a_mid: f64) -> f64 {
        -self.damping_force(theta_dot) - self.omega * self.omega * theta
            + (self.theta0 + theta).sin() * a_mid / self.radius
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_laws_agree_with_the_power_form() {
        for alpha in [0.0, 1.0, 0.5, 2.0] {
            let r = Rivulet::new(3.0, 10.0, alpha, 0.07, 1.0);
            let general = Rivulet {
                law: DampingLaw::Power(alpha),
                ..r
            };
            for td in [-0.3, 0.0, 0.02, 1.7] {
                let a = r.damping_force(td);
                let b = general.damping_force(td);
                let exact = 2.0 * 10.0 * 3.0 * f64::abs(td).powf(alpha) * td;
                assert!(
                    (a - exact).abs() <= 1e-14 * exact.abs().max(1e-300),
                    "{alpha} {td}"
                );
                assert!((b - exact).abs() <= 1e-14 * exact.abs().max(1e-300));
            }
        }
    }
}
