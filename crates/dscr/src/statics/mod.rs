//! Statics of the end effector as a point mass: the structure matrix, the weight it hangs
//! with, and the cable tensions that hold it ([`Robot::tension_distribution`](crate::Robot::tension_distribution)).
//!
//! At a position `P` the cables pull the end effector along the unit vectors `u_i` from `P`
//! to their exit points (the anchor, or the point where the cable leaves its pulley): the
//! columns of the structure matrix `A = [u_1 ... u_n]` (3 x n, no unit). The tensions
//! `t` (N) hold an external force `f` (N; the platform's weight `f = (0, 0, -m g)`) when
//!
//! ```text
//! A t + f = 0,        t_min,i <= t_i <= t_max,i
//! ```
//!
//! With three cables `A` is square and the tensions are unique. With n > 3 they form an
//! (n - 3)-dimensional set, and dscr takes the **minimum 2-norm distribution within the
//! limits**: the `t` with the smallest `|t|_2` among those that satisfy both. It is the
//! projection of the origin onto a convex polytope, so it is unique and moves continuously
//! with the pose and the load wherever the feasible set has an interior (no jumps along a
//! trajectory), it is the least tension (and so the least stretch) that holds the load, and it
//! is exact: feasibility is decided, not approximated. Without active limits it is the
//! pseudo-inverse solution `t = A^T (A A^T)^-1 (-f)`, the "closed-form" distribution of Pott
//! et al. (2009) with the reference at zero; the limits are then enforced by a dual active-set
//! method (Goldfarb and Idnani, 1983) that only ever solves 3 x 3 systems, on the stack.
//!
//! With all anchors above the end effector every `u_i` points up, so a null-space vector
//! `A v = 0` has tensions of both signs: pretension cannot raise all tensions at once, as it
//! can on a fully constrained robot. Where gravity alone leaves a cable below its minimum,
//! no distribution exists: the cable goes slack, and
//! [`TensionDistribution::slack_cables`] names it.

mod structure_matrix;
mod tension_distribution;

pub use structure_matrix::{MAX_CABLES, StructureMatrix};
pub use tension_distribution::{TensionDistribution, tension_distribution, tension_distributions};
