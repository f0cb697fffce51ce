//! Monte-Carlo and design sweeps: many independent runs, in parallel,
//! reduced to figures as they stream, reproducible whatever the thread
//! count or chunking.

pub mod engine;
pub mod harmonic;
pub mod monte_carlo;

pub use engine::{run_tasks, task_grid, BatchControl, Task};
