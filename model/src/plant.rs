//! The plant as an ODE: dynamics + friction + cylinder forces + external torque + end stops,
//! and its integration over a communication step with RK4 sub-steps no larger than `h_max`.
//! The plant FMU and every in-process simulation call exactly this.
//! STUB (owner: dynamics).
