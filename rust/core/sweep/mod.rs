//! Monte-Carlo and design sweeps: many independent runs, in parallel,
//! reduced to figures as they stream, reproducible whatever the thread
//! count or chunking.

pub mod engine;
pub mod harmonic;
pub mod interp_filters;
pub mod lane_reduce;
pub mod lanes;
pub mod monte_carlo;
pub mod stage_road;
pub mod stepped;

pub use engine::{run_task_groups, run_tasks, task_grid, BatchControl, Task};
