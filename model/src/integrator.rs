//! Fixed-step explicit Runge-Kutta 4 for the second-order system (q, dq).
//! STUB (owner: dynamics).
