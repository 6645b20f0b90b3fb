//! The exam's two exercises end to end on built-in scenarios (`nullspace demo`): exercise 1
//! (task priority, singularities, CLIK), exercise 2 (constrained dynamics, simulation) and
//! their closed forms.

pub mod exercise1;
pub mod exercise2;
pub mod formulas;
