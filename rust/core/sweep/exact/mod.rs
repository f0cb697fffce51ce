//! Exact shortcuts of a linear model's RK4: the linear map
//! ([`crate::model::linear_rk4::LinearStep`]) evaluated in closed form on the
//! sum of sines that is an ISO 8608 road ([`harmonic`]). The same map stepped
//! run by run, and the choice between them per realisation, are in
//! [`crate::sweep::monte_carlo`].

pub mod harmonic;
