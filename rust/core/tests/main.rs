//! Integration tests of the pure core (no Python).

mod acquire_tests;
mod comfort_tests;
mod linear_tests;
mod model_tests;
mod monte_carlo_tests;
mod road_tests;
mod sharp_edge_tests;
mod study_tests;
